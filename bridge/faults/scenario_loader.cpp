#include "scenario_loader.h"

#include <charconv>
#include <set>

#include <fmt/format.h>

#include "config/config_error.h"
#include "config/named_config_errors.h"
#include "config/param_schema.h"
#include "fault_kind.h"

namespace lauv::bridge {

namespace {


std::uint32_t read_can_id(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n.IsScalar()) throw ConfigError(file, line_of(n), key, "expected a string");
  const std::string& s = n.Scalar();
  unsigned long v = 0;
  const bool hex = s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
  const char* begin = s.data() + (hex ? 2 : 0);
  const auto r = std::from_chars(begin, s.data() + s.size(), v, hex ? 16 : 10);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v > 0x1FFFFFFFul)
    throw ConfigError(file, line_of(n), key, "expected a CAN ID (0x050 or 80)");
  return static_cast<std::uint32_t>(v);
}

// One value or a list of them.
template <typename One>
void each(const YAML::Node& v, One&& one) {
  if (v.IsSequence()) {
    for (const auto& x : v) one(x);
  } else {
    one(v);
  }
}

void read_where(const YAML::Node& where, const std::string& file, const can::Database& dbc, FaultTarget& t) {
  if (!where.IsMap() || where.size() != 1)
    throw ConfigError(file, line_of(where), "target.where", "expected one signal and its value, e.g. {BeaconId: 2}");
  if (!where.begin()->first.IsScalar()) throw ConfigError(file, line_of(where), "target.where", "the signal must be a name");
  t.where_signal = where.begin()->first.Scalar();
  ParamSchema value(ParamRules::kScenario);
  value.number(t.where_signal, &t.where_value, -1e300, 1e300, "", "the signal's value");
  value.apply_key(where, t.where_signal, file, "target.where");
  if (t.can_ids.empty()) throw ConfigError(file, line_of(where), "target.where", "where needs target.message (or id)");
  for (std::uint32_t id : t.can_ids) {
    const can::MessageDef* m = dbc.find_message(id);
    if (m == nullptr || m->find_signal(t.where_signal) == nullptr)
      throw ConfigError(file, line_of(where), "target.where", fmt::format("message 0x{:03X} has no signal '{}'", id, t.where_signal));
  }
}

void read_target(const YAML::Node& n, const std::string& file, const can::Database& dbc, FaultSpec& f) {
  FaultTarget& t = f.target;
  ParamSchema s(ParamRules::kScenario);
  s.text("vehicle", &f.vehicle, "which vehicle of a world")
      .text("link", &t.link, "can (or the interface) or a serial device")
      .text("device", &t.device, "a device-registry id or short name")
      .custom("id", "CAN IDs", [&](const YAML::Node& v, const std::string&, const std::string& key) {
        each(v, [&](const YAML::Node& x) { t.can_ids.push_back(read_can_id(x, file, key)); });
      })
      .custom("message", "DBC message names", [&](const YAML::Node& v, const std::string&, const std::string& key) {
        each(v, [&](const YAML::Node& x) {
          if (!x.IsScalar()) throw ConfigError(file, line_of(x), key, "expected a string");
          const std::string& name = x.Scalar();
          const can::MessageDef* m = dbc.find_message(name);
          if (m == nullptr) {
            std::vector<std::string> names;
            for (const auto& msg : dbc.messages()) names.push_back(msg.name);
            throw ConfigError(file, line_of(x), key, fmt::format("no message '{}' in {}{}", name, dbc.source(), allowed_words_hint(name, names)));
          }
          t.can_ids.push_back(m->id);
          t.messages.push_back(name);
        });
      })
      .choice("direction", {"to_onboard", "from_onboard", "both"}, [&](size_t i) { t.direction = static_cast<FaultDirection>(i); },
              "which way")
      .integer("fin", &t.fin, 0, 7, "the servo, 0-based")
      .choice("field", Condition::variables(), [&](size_t i) { t.field = Condition::variables()[i]; }, "the reading a device fault changes")
      .check([&]() -> std::string {
        return t.field == "t_s" || t.field == "speed_m_s" ? "t_s and speed_m_s cannot be faulted" : "";
      })
      .custom("where", "one signal and its value",
              [&](const YAML::Node& v, const std::string&, const std::string&) { read_where(v, file, dbc, t); })
      .apply_order({"vehicle", "link", "device", "id", "message", "direction", "fin", "where", "field"});
  s.apply(n, file, "target");
}

const std::vector<std::string> kTriggerEvents{"start", "first_command", "first_serial_request"};

void read_trigger(const NamedConfigErrors& c, const YAML::Node& n, FaultSpec& f) {
  const std::string& file = c.file;
  ParamSchema s(ParamRules::kScenario);
  s.number("at_s", &f.trigger.at_s, 0.0, 1e300, "s", "virtual time")
      .choice("after", kTriggerEvents, [&](size_t i) { f.trigger.after_event = kTriggerEvents[i]; }, "an event")
      .number("plus_s", &f.trigger.plus_s, 0.0, 1e300, "s", "after the event")
      .text("when", &f.trigger.when_text, "a condition on the vehicle's state");
  c.reading([&] { s.check_keys(n, file, "trigger"); });
  const int forms = (n["at_s"] ? 1 : 0) + (n["after"] ? 1 : 0) + (n["when"] ? 1 : 0);
  if (forms > 1) c.fail(n, "trigger", "give one of at_s, after or when");
  c.reading([&] {
    s.apply_key(n, "at_s", file, "trigger");
    s.apply_key(n, "after", file, "trigger");
  });
  if (n["plus_s"] && !n["after"]) c.fail(n["plus_s"], "trigger.plus_s", "plus_s goes with after");
  c.reading([&] {
    s.apply_key(n, "plus_s", file, "trigger");
    s.apply_key(n, "when", file, "trigger");
  });
  if (n["when"]) {
    try {
      f.trigger.when = Condition::parse(f.trigger.when_text);
    } catch (const std::invalid_argument& e) {
      c.fail(n["when"], "trigger.when", e.what());
    }
  }
}

void read_repeat(const NamedConfigErrors& c, const YAML::Node& r, FaultSpec& f) {
  ParamSchema s(ParamRules::kScenario);
  s.integer("count", &f.repeat_count, 0, 1000000, "activations in all (0: forever)")
      .number("every_s", &f.repeat_every_s, 0.0, 1e300, "s", "between activation starts");
  c.reading([&] { s.apply(r, c.file, "repeat"); });
  if (!f.trigger.when && f.repeat_count != 1 && f.repeat_every_s <= 0.0)
    c.fail(r, "repeat.every_s", "a repeated time trigger needs every_s > 0");
  if (f.duration_s && f.repeat_every_s > 0.0 && *f.duration_s > f.repeat_every_s)
    c.fail(r, "repeat.every_s", "every_s must be at least duration_s");
}

void read_params(const NamedConfigErrors& c, const YAML::Node& fault, const can::Database& dbc, FaultSpec& f) {
  // Absent: read as an empty mapping (the kind's own defaults, then what it cannot do without).
  const YAML::Node n = fault["params"] ? fault["params"] : YAML::Node(YAML::NodeType::Map);
  std::unique_ptr<FaultParams> params = f.kind->make_params();
  ParamSchema s(ParamRules::kScenario);
  params->declare(s);
  c.reading([&] { s.apply(n, c.file, "params"); });
  std::set<std::string> given;
  for (const auto& kv : n) given.insert(kv.first.Scalar());
  const auto fail = [&](const FaultProblem& p) { c.fail(p.at == FaultProblem::At::kParams ? n : fault, p.key, p.message); };
  if (const auto p = params->missing(given)) fail(*p);
  if (const auto p = params->against_dbc(f.target, dbc)) fail(*p);
  f.params = std::move(params);
}

// What the kind needs its target to name.
void check_target(const NamedConfigErrors& c, const YAML::Node& n, const FaultSpec& f) {
  const FaultTarget& t = f.target;
  const FaultTargetNeeds& needs = f.kind->needs;
  const char* kind = f.kind->name;
  if (needs.link_or_device && t.link.empty() && t.device.empty() && t.can_ids.empty())
    c.fail(n, "target", fmt::format("{} needs a target: link, device, id or message", kind));
  if (needs.device && t.device.empty()) c.fail(n, "target.device", fmt::format("{} needs target.device", kind));
  if (needs.field && t.field.empty()) c.fail(n, "target.field", fmt::format("{} needs target.field", kind));
  if (needs.fin && t.fin < 0) c.fail(n, "target.fin", fmt::format("{} needs target.fin (0-based servo number)", kind));
  if (needs.serial_link && t.link.empty() && t.device.empty())
    c.fail(n, "target.link", fmt::format("{} needs a serial link (target.link or target.device)", kind));
  if (const auto p = f.params->against_target(kind, t)) c.fail(n, p->key, p->message);
}

}  // namespace

FaultSpec parse_fault(const YAML::Node& n, const std::string& source, const can::Database& dbc) {
  NamedConfigErrors c{source, "fault", ""};
  FaultSpec f;
  std::string kind_name;
  ParamSchema s(ParamRules::kScenario);
  s.text("name", &f.name, "for listings and clearing")
      .text("kind", &kind_name, "the fault kind")
      .custom("target", "what fails", [&](const YAML::Node& v, const std::string&, const std::string&) { read_target(v, source, dbc, f); })
      .custom("params", "the kind's own", [](const YAML::Node&, const std::string&, const std::string&) {})
      .custom("trigger", "when", [](const YAML::Node&, const std::string&, const std::string&) {})
      .number("duration_s", &f.duration_s, 0.0, 1e300, "s", "absent: until cleared")
      .custom("repeat", "activations", [](const YAML::Node&, const std::string&, const std::string&) {})
      .number("chance", &f.chance, 0.0, 1.0, "", "that an activation happens at all");
  s.check_keys(n, source, "");
  f.origin = FaultOrigin{source, line_of(n)};
  s.apply_key(n, "name", source, "");
  c.name = f.name;
  if (!n["kind"]) c.fail(n, "kind", "every fault needs a kind");
  c.reading([&] { s.apply_key(n, "kind", source, ""); });
  f.kind = find_fault_kind(kind_name);
  if (f.kind == nullptr) {
    std::vector<std::string> names;
    for (const FaultKind* k : fault_kinds()) names.emplace_back(k->name);
    c.fail(n["kind"], "kind", fmt::format("unknown fault kind '{}'{}", kind_name, allowed_words_hint(kind_name, names)));
  }
  if (f.name.empty()) f.name = f.kind->name;
  c.name = f.name;
  c.reading([&] { s.apply_key(n, "target", source, ""); });
  read_params(c, n, dbc, f);
  if (n["trigger"]) read_trigger(c, n["trigger"], f);
  c.reading([&] {
    s.apply_key(n, "duration_s", source, "");
    s.apply_key(n, "chance", source, "");
  });
  if (n["repeat"]) read_repeat(c, n["repeat"], f);
  check_target(c, n, f);
  return f;
}

std::vector<FaultSpec> parse_faults(const YAML::Node& node, const std::string& source, const can::Database& dbc) {
  std::vector<FaultSpec> out;
  each(node, [&](const YAML::Node& f) { out.push_back(parse_fault(f, source, dbc)); });
  return out;
}

Scenario load_scenario_file(const std::string& path, const can::Database& dbc) {
  const YAML::Node root = load_yaml_file(path);
  if (!root.IsMap()) throw ConfigError(path, line_of(root), "", "a scenario is a mapping with `faults:` (a list)");
  Scenario scenario;
  ParamSchema s(ParamRules::kScenario);
  s.text("name", &scenario.name, "the scenario's")
      .text("description", &scenario.description, "what it shows")
      .custom("faults", "a list of faults", [](const YAML::Node&, const std::string&, const std::string&) {});
  s.check_keys(root, path, "");
  s.apply_key(root, "name", path, "");
  s.apply_key(root, "description", path, "");
  if (!root["faults"] || !root["faults"].IsSequence()) throw ConfigError(path, line_of(root), "faults", "a scenario needs `faults:`, a list");
  scenario.faults = parse_faults(root["faults"], path, dbc);
  return scenario;
}

}  // namespace lauv::bridge
