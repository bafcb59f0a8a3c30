#include "scenario_loader.h"

#include <charconv>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include "candump.h"
#include "config/config_error.h"
#include "config/param_schema.h"

namespace lauv::bridge {

namespace {

struct KindInfo {
  FaultKind kind;
  const char* name;
  std::vector<std::string> params;
  const char* summary;
};

const std::vector<KindInfo>& kinds() {
  static const std::vector<KindInfo> k{
      {FaultKind::kDrop, "drop", {"probability", "every_nth"}, "lose matching frames/chunks"},
      {FaultKind::kDelay, "delay", {"delay_s", "jitter_s", "keep_order"}, "hold matching frames delay_s + U(0, jitter_s)"},
      {FaultKind::kDuplicate, "duplicate", {"probability", "copies"}, "send matching frames again"},
      {FaultKind::kReorder, "reorder", {"probability"}, "swap a matching frame with the next one"},
      {FaultKind::kCorrupt, "corrupt", {"probability", "mode", "bits", "dlc", "keep_bytes"},
       "flip payload bits, break the CRC, wrong DLC, truncate serial bytes"},
      {FaultKind::kInject, "inject", {"frame", "bytes", "rate_hz"}, "put a frame (ID#DATA) or bytes on the link, once or at rate_hz"},
      {FaultKind::kFlood, "flood", {"frame", "bytes", "rate_hz"}, "a babbling node sending a frame (CAN) or bytes (serial) at rate_hz"},
      {FaultKind::kSilence, "silence", {}, "a device sends nothing at all"},
      {FaultKind::kBusOff, "bus_off", {}, "the bridge's side of the CAN interface is gone: nothing in or out"},
      {FaultKind::kGarbage, "garbage", {"rate_hz"}, "random bytes on a serial line"},
      {FaultKind::kBaudMismatch, "baud_mismatch", {"baud"}, "every byte garbled as read at another baud rate"},
      {FaultKind::kSignal, "signal", {"signal", "set", "offset", "probability"}, "a DBC signal set or offset, frame re-sealed"},
      {FaultKind::kCounter, "counter", {"mode", "skip"}, "E2E counter frozen, reset at activation, or skipping"},
      {FaultKind::kFrozen, "frozen", {}, "the device's readings stuck at their values at activation"},
      {FaultKind::kBias, "bias", {"value"}, "a reading offset by value"},
      {FaultKind::kDrift, "drift", {"rate"}, "a reading offset growing at rate per second"},
      {FaultKind::kNoise, "noise", {"sigma"}, "extra white noise on a reading"},
      {FaultKind::kSpikes, "spikes", {"magnitude", "probability"}, "outliers of +-magnitude on a fraction of the samples"},
      {FaultKind::kDropout, "dropout", {}, "a device's data messages or replies stop; heartbeats go on"},
      {FaultKind::kReboot, "reboot", {}, "power cycle: the device boots again"},
      {FaultKind::kErrorReply, "error_reply", {"code"},
       "every request answered with the protocol's error reply (Keller exception 2, LUCL error frame E2 by default)"},
      {FaultKind::kGpsNoFix, "gps_no_fix", {}, "the GPS receiver loses its fix"},
      {FaultKind::kFinStuck, "fin_stuck", {"angle_deg"}, "a fin jammed at angle_deg (default: where it is)"},
      {FaultKind::kFinSlow, "fin_slow", {"slew_deg_s"}, "a fin's servo slew rate limited"},
      {FaultKind::kThrustLoss, "thrust_loss", {"value"}, "the propeller gives `value` (0..1) of its thrust"},
      {FaultKind::kThrusterDead, "thruster_dead", {}, "the motor does not turn"},
      {FaultKind::kThrusterReversed, "thruster_reversed", {}, "the motor turns the wrong way"},
      {FaultKind::kLeak, "leak", {"rate_N_s", "max_N", "position_m"}, "water in the hull: weight growing at rate_N_s up to max_N"},
      {FaultKind::kCurrent, "current", {"current_ned_m_s"}, "the water current changes (restored when cleared)"},
  };
  return k;
}

const KindInfo* find_kind(const std::string& name) {
  for (const auto& k : kinds())
    if (name == k.name) return &k;
  return nullptr;
}

struct Ctx {
  std::string source;
  std::string fault;  // name, for messages
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& message) const {
    throw ConfigError(source, line_of(node), key, (fault.empty() ? "" : "fault '" + fault + "': ") + message);
  }
};

std::string hint(const std::string& key, const std::vector<std::string>& allowed) {
  std::string best;
  size_t best_d = 4;
  for (const auto& a : allowed) {
    const size_t d = edit_distance(key, a);
    if (d < best_d) {
      best_d = d;
      best = a;
    }
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  return (best.empty() ? "" : fmt::format(" (did you mean '{}'?)", best)) + (list.empty() ? " (takes none)" : " (allowed: " + list + ")");
}

void check_keys(const Ctx& c, const YAML::Node& map, const std::string& where, const std::vector<std::string>& allowed) {
  if (!map.IsMap()) c.fail(map, where, "expected a mapping");
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) c.fail(kv.first, where, "a key must be a plain name, not a list or a mapping");
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == key;
    if (!ok) c.fail(kv.first, where.empty() ? key : where + "." + key, "unknown key" + hint(key, allowed));
  }
}

double number(const Ctx& c, const YAML::Node& n, const std::string& key, double lo = -1e300, double hi = 1e300) {
  double v = 0.0;
  bool ok = n.IsScalar();
  if (ok) {
    const std::string s = n.as<std::string>();
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    ok = r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v);
  }
  if (!ok) c.fail(n, key, "expected a number");
  if (v < lo || v > hi) c.fail(n, key, fmt::format("{} is out of range [{}, {}]", v, lo, hi));
  return v;
}

int integer(const Ctx& c, const YAML::Node& n, const std::string& key, int lo, int hi) {
  const double v = number(c, n, key, lo, hi);
  if (v != std::floor(v)) c.fail(n, key, "expected a whole number");
  return static_cast<int>(v);
}

std::string text(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) c.fail(n, key, "expected a string");
  return n.as<std::string>();
}

bool boolean(const Ctx& c, const YAML::Node& n, const std::string& key) {
  const std::string s = n.IsScalar() ? n.as<std::string>() : "";
  if (s == "true" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "no" || s == "off") return false;
  c.fail(n, key, "expected true or false");
}

std::string choice(const Ctx& c, const YAML::Node& n, const std::string& key, const std::vector<std::string>& options) {
  const std::string s = text(c, n, key);
  for (const auto& o : options)
    if (o == s) return s;
  c.fail(n, key, fmt::format("'{}' is not one of{}", s, hint(s, options)));
}

std::vector<double> vector3(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 3) c.fail(n, key, "expected a list of 3 numbers [x, y, z]");
  return {number(c, n[0], key), number(c, n[1], key), number(c, n[2], key)};
}

std::uint32_t can_id(const Ctx& c, const YAML::Node& n, const std::string& key) {
  const std::string s = text(c, n, key);
  unsigned long v = 0;
  const bool hex = s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
  const char* begin = s.data() + (hex ? 2 : 0);
  const auto r = std::from_chars(begin, s.data() + s.size(), v, hex ? 16 : 10);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v > 0x1FFFFFFFul) c.fail(n, key, "expected a CAN ID (0x050 or 80)");
  return static_cast<std::uint32_t>(v);
}

std::vector<std::uint8_t> hex_bytes(const Ctx& c, const YAML::Node& n, const std::string& key) {
  std::string s = text(c, n, key);
  std::string digits;
  for (char ch : s)
    if (ch != ' ' && ch != ':') digits += ch;
  if (digits.empty() || digits.size() % 2 != 0) c.fail(n, key, "expected hex bytes, e.g. \"FA 30 04 43\"");
  std::vector<std::uint8_t> out;
  for (size_t i = 0; i < digits.size(); i += 2) {
    unsigned v = 0;
    const auto r = std::from_chars(digits.data() + i, digits.data() + i + 2, v, 16);
    if (r.ec != std::errc() || r.ptr != digits.data() + i + 2) c.fail(n, key, "expected hex bytes, e.g. \"FA 30 04 43\"");
    out.push_back(static_cast<std::uint8_t>(v));
  }
  return out;
}

void parse_target(const Ctx& c, const YAML::Node& n, const can::Database& dbc, FaultSpec& f) {
  check_keys(c, n, "target", {"vehicle", "link", "device", "id", "message", "direction", "fin", "field", "where"});
  FaultTarget& t = f.target;
  if (n["vehicle"]) f.vehicle = text(c, n["vehicle"], "target.vehicle");
  if (n["link"]) t.link = text(c, n["link"], "target.link");
  if (n["device"]) t.device = text(c, n["device"], "target.device");
  auto ids = [&](const YAML::Node& v, const std::string& key, bool by_name) {
    auto one = [&](const YAML::Node& x) {
      if (!by_name) {
        t.can_ids.push_back(can_id(c, x, key));
        return;
      }
      const std::string name = text(c, x, key);
      const can::MessageDef* m = dbc.find_message(name);
      if (m == nullptr) {
        std::vector<std::string> names;
        for (const auto& msg : dbc.messages()) names.push_back(msg.name);
        c.fail(x, key, fmt::format("no message '{}' in {}{}", name, dbc.source(), hint(name, names)));
      }
      t.can_ids.push_back(m->id);
      t.messages.push_back(name);
    };
    if (v.IsSequence()) {
      for (const auto& x : v) one(x);
    } else {
      one(v);
    }
  };
  if (n["id"]) ids(n["id"], "target.id", false);
  if (n["message"]) ids(n["message"], "target.message", true);
  if (n["direction"]) {
    const std::string d = choice(c, n["direction"], "target.direction", {"to_onboard", "from_onboard", "both"});
    t.direction = d == "to_onboard" ? FaultDirection::kToOnboard : d == "from_onboard" ? FaultDirection::kFromOnboard : FaultDirection::kBoth;
  }
  if (n["fin"]) t.fin = integer(c, n["fin"], "target.fin", 0, 7);
  if (n["where"]) {
    const YAML::Node& where = n["where"];
    if (!where.IsMap() || where.size() != 1) c.fail(where, "target.where", "expected one signal and its value, e.g. {BeaconId: 2}");
    if (!where.begin()->first.IsScalar()) c.fail(where, "target.where", "the signal must be a name");
    t.where_signal = where.begin()->first.as<std::string>();
    t.where_value = number(c, where.begin()->second, "target.where." + t.where_signal);
    if (t.can_ids.empty()) c.fail(where, "target.where", "where needs target.message (or id)");
    for (std::uint32_t id : t.can_ids) {
      const can::MessageDef* m = dbc.find_message(id);
      if (m == nullptr || m->find_signal(t.where_signal) == nullptr)
        c.fail(where, "target.where", fmt::format("message 0x{:03X} has no signal '{}'", id, t.where_signal));
    }
  }
  if (n["field"]) {
    t.field = choice(c, n["field"], "target.field", Condition::variables());
    if (t.field == "t_s" || t.field == "speed_m_s") c.fail(n["field"], "target.field", "t_s and speed_m_s cannot be faulted");
  }
}

void parse_params(const Ctx& c, const YAML::Node& n, const KindInfo& kind, FaultSpec& f) {
  check_keys(c, n, "params", kind.params);
  FaultParams& p = f.params;
  auto has = [&](const char* k) { return static_cast<bool>(n[k]); };
  if (has("probability")) p.probability = number(c, n["probability"], "params.probability", 0.0, 1.0);
  if (has("every_nth")) p.every_nth = integer(c, n["every_nth"], "params.every_nth", 1, 1000000);
  if (has("delay_s")) p.delay_s = number(c, n["delay_s"], "params.delay_s", 0.0, 60.0);
  if (has("jitter_s")) p.jitter_s = number(c, n["jitter_s"], "params.jitter_s", 0.0, 60.0);
  if (has("keep_order")) p.keep_order = boolean(c, n["keep_order"], "params.keep_order");
  if (has("copies")) p.copies = integer(c, n["copies"], "params.copies", 1, 100);
  if (has("mode") && kind.kind == FaultKind::kCorrupt)
    p.corrupt_mode = choice(c, n["mode"], "params.mode", {"bits", "crc", "dlc", "truncate"});
  if (has("mode") && kind.kind == FaultKind::kCounter) p.counter_mode = choice(c, n["mode"], "params.mode", {"freeze", "reset", "skip"});
  if (has("bits")) p.bits = integer(c, n["bits"], "params.bits", 1, 64);
  if (has("dlc")) p.dlc = integer(c, n["dlc"], "params.dlc", 0, 8);
  if (has("keep_bytes")) p.keep_bytes = integer(c, n["keep_bytes"], "params.keep_bytes", 0, 4096);
  if (has("frame")) {
    p.frame = text(c, n["frame"], "params.frame");
    // ID#DATA with an ID of 1 to 8 hex digits (more than 3: extended), data without separators, no remote frame.
    constexpr can::CandumpFrameSyntax kFaultFrame{.any_id_width = true, .remote = false, .byte_dots = false};
    std::string why;
    const can::CandumpFrameKind parsed = can::parse_candump_frame(p.frame, p.can_frame, why, kFaultFrame);
    if (parsed == can::CandumpFrameKind::kMalformed)
      c.fail(n["frame"], "params.frame", fmt::format("'{}' is not a CAN frame in candump syntax (e.g. 010#0102030405060708)", p.frame));
    if (parsed != can::CandumpFrameKind::kFrame)  // an error frame's flag is beyond 29 bits too
      c.fail(n["frame"], "params.frame", fmt::format("'{}': the ID does not fit in {} bits", p.frame, p.can_frame.extended ? 29 : 11));
  }
  if (has("bytes")) p.bytes = hex_bytes(c, n["bytes"], "params.bytes");
  if (has("rate_hz")) p.rate_hz = number(c, n["rate_hz"], "params.rate_hz", 0.0, 100000.0);
  if (has("signal")) p.signal = text(c, n["signal"], "params.signal");
  if (has("set")) p.set_value = number(c, n["set"], "params.set");
  if (has("offset")) p.offset = number(c, n["offset"], "params.offset");
  if (has("skip")) p.skip = integer(c, n["skip"], "params.skip", 1, 15);
  if (has("value")) p.value = number(c, n["value"], "params.value");
  if (has("rate")) p.rate = number(c, n["rate"], "params.rate");
  if (has("sigma")) p.sigma = number(c, n["sigma"], "params.sigma", 0.0);
  if (has("magnitude")) p.magnitude = number(c, n["magnitude"], "params.magnitude");
  if (has("angle_deg")) p.angle_deg = number(c, n["angle_deg"], "params.angle_deg", -90.0, 90.0);
  if (has("slew_deg_s")) p.slew_deg_s = number(c, n["slew_deg_s"], "params.slew_deg_s", 0.0);
  if (has("rate_N_s")) p.rate_N_s = number(c, n["rate_N_s"], "params.rate_N_s", 0.0, kMaxLeakRate_N_s);
  if (has("max_N")) p.max_N = number(c, n["max_N"], "params.max_N", 0.0, kMaxLeakWeight_N);
  if (has("position_m")) {
    p.position_m = vector3(c, n["position_m"], "params.position_m");
    for (double x : p.position_m)
      if (std::abs(x) > kMaxLeakOffset_m)
        c.fail(n["position_m"], "params.position_m", fmt::format("{} m is out of range [-{}, {}]", x, kMaxLeakOffset_m, kMaxLeakOffset_m));
  }
  if (has("current_ned_m_s")) {
    p.current_ned_m_s = vector3(c, n["current_ned_m_s"], "params.current_ned_m_s");
    const double speed = std::hypot(p.current_ned_m_s[0], p.current_ned_m_s[1], p.current_ned_m_s[2]);
    if (!(speed <= kMaxWaterCurrent_m_s))
      c.fail(n["current_ned_m_s"], "params.current_ned_m_s",
             fmt::format("a current of {} m/s is above {} m/s, not water the LAUV can be in", speed, kMaxWaterCurrent_m_s));
  }
  if (has("code")) p.code = integer(c, n["code"], "params.code", 1, 255);
  if (has("baud")) p.baud = integer(c, n["baud"], "params.baud", 50, 4000000);

  // What each kind cannot do without.
  auto need = [&](bool ok, const char* key, const char* why) {
    if (!ok) c.fail(n, std::string("params.") + key, why);
  };
  switch (kind.kind) {
    case FaultKind::kDelay: need(has("delay_s") || has("jitter_s"), "delay_s", "delay needs delay_s and/or jitter_s"); break;
    case FaultKind::kInject:
      need(has("frame") != has("bytes"), "frame", "inject needs exactly one of frame (CAN) or bytes (serial)");
      break;
    case FaultKind::kFlood:
      need(has("frame") != has("bytes"), "frame", "flood needs exactly one of frame (CAN) or bytes (serial)");
      need(p.rate_hz > 0, "rate_hz", "flood needs rate_hz > 0");
      break;
    case FaultKind::kGarbage: need(p.rate_hz > 0, "rate_hz", "garbage needs rate_hz > 0"); break;
    case FaultKind::kSignal:
      need(has("signal"), "signal", "signal needs the signal's name");
      need(has("set") || has("offset"), "set", "signal needs set or offset");
      break;
    case FaultKind::kBias: need(has("value"), "value", "bias needs value"); break;
    case FaultKind::kDrift: need(has("rate"), "rate", "drift needs rate (per second)"); break;
    case FaultKind::kNoise: need(p.sigma > 0, "sigma", "noise needs sigma > 0"); break;
    case FaultKind::kSpikes: need(has("magnitude"), "magnitude", "spikes needs magnitude"); break;
    case FaultKind::kFinSlow: need(p.slew_deg_s > 0, "slew_deg_s", "fin_slow needs slew_deg_s > 0"); break;
    case FaultKind::kThrustLoss:
      need(has("value") && p.value >= 0.0 && p.value <= 1.0, "value", "thrust_loss needs value in [0, 1] (the thrust left)");
      break;
    case FaultKind::kLeak: need(p.rate_N_s > 0 && p.max_N > 0, "rate_N_s", "leak needs rate_N_s > 0 and max_N > 0"); break;
    case FaultKind::kCurrent: need(has("current_ned_m_s"), "current_ned_m_s", "current needs current_ned_m_s [n, e, d]"); break;
    case FaultKind::kBaudMismatch: need(p.baud > 0, "baud", "baud_mismatch needs baud"); break;
    default: break;
  }
}

void parse_trigger(const Ctx& c, const YAML::Node& n, FaultSpec& f) {
  check_keys(c, n, "trigger", {"at_s", "after", "plus_s", "when"});
  const int forms = (n["at_s"] ? 1 : 0) + (n["after"] ? 1 : 0) + (n["when"] ? 1 : 0);
  if (forms > 1) c.fail(n, "trigger", "give one of at_s, after or when");
  if (n["at_s"]) f.trigger.at_s = number(c, n["at_s"], "trigger.at_s", 0.0);
  if (n["after"]) f.trigger.after_event = choice(c, n["after"], "trigger.after", {"start", "first_command", "first_serial_request"});
  if (n["plus_s"]) {
    if (!n["after"]) c.fail(n["plus_s"], "trigger.plus_s", "plus_s goes with after");
    f.trigger.plus_s = number(c, n["plus_s"], "trigger.plus_s", 0.0);
  }
  if (n["when"]) {
    f.trigger.when_text = text(c, n["when"], "trigger.when");
    try {
      f.trigger.when = Condition::parse(f.trigger.when_text);
    } catch (const std::invalid_argument& e) {
      c.fail(n["when"], "trigger.when", e.what());
    }
  }
}

void check_target(const Ctx& c, const YAML::Node& n, FaultSpec& f) {
  const FaultTarget& t = f.target;
  const bool any_link_target = !t.link.empty() || !t.device.empty() || !t.can_ids.empty();
  if (is_link_fault(f.kind) && !any_link_target && f.kind != FaultKind::kBusOff && f.kind != FaultKind::kInject &&
      f.kind != FaultKind::kFlood)
    c.fail(n, "target", fmt::format("{} needs a target: link, device, id or message", to_string(f.kind)));
  if ((f.kind == FaultKind::kSilence || f.kind == FaultKind::kDropout || f.kind == FaultKind::kReboot || f.kind == FaultKind::kErrorReply ||
       is_device_fault(f.kind)) && t.device.empty())
    c.fail(n, "target.device", fmt::format("{} needs target.device", to_string(f.kind)));
  const bool needs_field = f.kind == FaultKind::kBias || f.kind == FaultKind::kDrift || f.kind == FaultKind::kNoise ||
                           f.kind == FaultKind::kSpikes;
  if (needs_field && t.field.empty()) c.fail(n, "target.field", fmt::format("{} needs target.field", to_string(f.kind)));
  if ((f.kind == FaultKind::kFinStuck || f.kind == FaultKind::kFinSlow) && t.fin < 0)
    c.fail(n, "target.fin", fmt::format("{} needs target.fin (0-based servo number)", to_string(f.kind)));
  if ((f.kind == FaultKind::kGarbage || f.kind == FaultKind::kBaudMismatch) && t.link.empty() && t.device.empty())
    c.fail(n, "target.link", fmt::format("{} needs a serial link (target.link or target.device)", to_string(f.kind)));
  if ((f.kind == FaultKind::kInject || f.kind == FaultKind::kFlood) && !f.params.bytes.empty() && t.link.empty() && t.device.empty())
    c.fail(n, "target.link", fmt::format("{} bytes needs a serial link (target.link or target.device)", to_string(f.kind)));
}

}  // namespace

std::vector<std::string> fault_param_keys(FaultKind kind) {
  for (const auto& k : kinds())
    if (k.kind == kind) return k.params;
  return {};
}

std::string describe_fault_kinds() {
  std::string out;
  for (const auto& k : kinds()) {
    std::string params;
    for (const auto& p : k.params) params += (params.empty() ? "" : ", ") + p;
    out += fmt::format("  {:<18} {}{}\n", k.name, k.summary, params.empty() ? "" : " [" + params + "]");
  }
  return out;
}

const char* to_string(FaultKind kind) {
  for (const auto& k : kinds())
    if (k.kind == kind) return k.name;
  return "?";
}

std::optional<FaultKind> fault_kind_from_string(const std::string& name) {
  if (const KindInfo* k = find_kind(name)) return k->kind;
  return std::nullopt;
}

bool is_link_fault(FaultKind k) { return k <= FaultKind::kCounter; }
bool is_device_fault(FaultKind k) { return k >= FaultKind::kFrozen && k <= FaultKind::kGpsNoFix && k != FaultKind::kDropout && k != FaultKind::kReboot; }
bool is_physics_fault(FaultKind k) { return k >= FaultKind::kFinStuck; }

FaultSpec parse_fault(const YAML::Node& n, const std::string& source, const can::Database& dbc) {
  Ctx c{source, ""};
  check_keys(c, n, "", {"name", "kind", "target", "params", "trigger", "duration_s", "repeat", "chance"});
  FaultSpec f;
  f.origin = fmt::format("{}:{}", source, line_of(n));
  if (n["name"]) f.name = text(c, n["name"], "name");
  c.fault = f.name;
  if (!n["kind"]) c.fail(n, "kind", "every fault needs a kind");
  const std::string kind_name = text(c, n["kind"], "kind");
  const KindInfo* kind = find_kind(kind_name);
  if (kind == nullptr) {
    std::vector<std::string> names;
    for (const auto& k : kinds()) names.emplace_back(k.name);
    c.fail(n["kind"], "kind", fmt::format("unknown fault kind '{}'{}", kind_name, hint(kind_name, names)));
  }
  f.kind = kind->kind;
  if (f.name.empty()) f.name = kind->name;
  c.fault = f.name;
  if (n["target"]) parse_target(c, n["target"], dbc, f);
  if (n["params"]) {
    parse_params(c, n["params"], *kind, f);
  } else {
    parse_params(c, YAML::Node(YAML::NodeType::Map), *kind, f);
  }
  if (f.kind == FaultKind::kSignal) {
    for (std::uint32_t id : f.target.can_ids) {
      const can::MessageDef* m = dbc.find_message(id);
      if (m == nullptr || m->find_signal(f.params.signal) == nullptr)
        c.fail(n["params"], "params.signal", fmt::format("message 0x{:03X} has no signal '{}'", id, f.params.signal));
    }
    if (f.target.can_ids.empty()) c.fail(n, "target.message", "signal needs target.message (or id)");
  }
  if (n["trigger"]) parse_trigger(c, n["trigger"], f);
  if (n["duration_s"]) f.duration_s = number(c, n["duration_s"], "duration_s", 0.0);
  if (n["chance"]) f.chance = number(c, n["chance"], "chance", 0.0, 1.0);
  if (n["repeat"]) {
    const YAML::Node& r = n["repeat"];
    check_keys(c, r, "repeat", {"count", "every_s"});
    if (r["count"]) f.repeat_count = integer(c, r["count"], "repeat.count", 0, 1000000);
    if (r["every_s"]) f.repeat_every_s = number(c, r["every_s"], "repeat.every_s", 0.0);
    if (!f.trigger.when && f.repeat_count != 1 && f.repeat_every_s <= 0.0)
      c.fail(r, "repeat.every_s", "a repeated time trigger needs every_s > 0");
    if (f.duration_s && f.repeat_every_s > 0.0 && *f.duration_s > f.repeat_every_s)
      c.fail(r, "repeat.every_s", "every_s must be at least duration_s");
  }
  check_target(c, n, f);
  return f;
}

std::vector<FaultSpec> parse_faults(const YAML::Node& node, const std::string& source, const can::Database& dbc) {
  std::vector<FaultSpec> out;
  if (node.IsSequence()) {
    for (const auto& f : node) out.push_back(parse_fault(f, source, dbc));
  } else {
    out.push_back(parse_fault(node, source, dbc));
  }
  return out;
}

Scenario load_scenario_file(const std::string& path, const can::Database& dbc) {
  const YAML::Node root = load_yaml_file(path);
  Ctx c{path, ""};
  if (!root.IsMap()) c.fail(root, "", "a scenario is a mapping with `faults:` (a list)");
  check_keys(c, root, "", {"name", "description", "faults"});
  Scenario s;
  if (root["name"]) s.name = text(c, root["name"], "name");
  if (root["description"]) s.description = text(c, root["description"], "description");
  if (!root["faults"] || !root["faults"].IsSequence()) c.fail(root, "faults", "a scenario needs `faults:`, a list");
  s.faults = parse_faults(root["faults"], path, dbc);
  return s;
}

}  // namespace lauv::bridge
