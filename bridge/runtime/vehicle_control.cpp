// The control commands about one vehicle (its devices, links, faults, water), as the world's
// runner routes them (ctl --vehicle NAME; the only vehicle when there is one).
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "config/config_error.h"
#include "control/control_protocol.h"
#include "faults/scenario_loader.h"
#include "logging/log_text.h"
#include "vehicle_runner.h"

namespace lauv::bridge {

nlohmann::ordered_json VehicleRunner::cmd_devices(const nlohmann::json&) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& runtime : runtimes_) runtime->devices_json(list);
  return {{"devices", list}};
}

nlohmann::ordered_json VehicleRunner::cmd_links(const nlohmann::json&) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& runtime : runtimes_) runtime->links_json(list);
  return {{"links", list}};
}

nlohmann::ordered_json VehicleRunner::cmd_faults(const nlohmann::json&) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& e : faults_->faults())
    list.push_back({{"id", e.id},
                    {"name", log_text(e.spec.name)},
                    {"kind", to_string(e.spec.kind)},
                    {"state", to_string(e.state)},
                    {"activations", e.activations},
                    {"frames_touched", e.frames_touched},
                    {"description", log_text(faults_->describe(e))},
                    {"origin", log_text(to_string(e.spec.origin))}});
  return {{"t_sim_s", simulation().state().time_s}, {"faults", list}};
}

nlohmann::ordered_json VehicleRunner::cmd_add_fault(const nlohmann::json& args, const std::string& origin) {
  const double t_now = simulation().state().time_s;
  const bool one = args.contains("fault"), many = args.contains("faults");
  if (one == many) throw ControlError("add-fault takes args {\"fault\": {...}} or {\"faults\": [...]}");
  const nlohmann::json& body = one ? args["fault"] : args["faults"];
  if (one ? !body.is_object() : !body.is_array()) throw ControlError(one ? "\"fault\" must be an object" : "\"faults\" must be a list");
  std::vector<FaultSpec> specs;
  try {
    specs = parse_faults(YAML::Load(body.dump()), origin, dbc_);  // JSON is YAML: one parser
  } catch (const ConfigError& e) {
    throw ControlError(e.what());
  }
  nlohmann::ordered_json ids = nlohmann::ordered_json::array();
  for (auto& spec : specs) {
    if (!spec.vehicle.empty() && spec.vehicle != name_)
      throw ControlError(fmt::format("the fault '{}' names vehicle '{}', the command is for '{}'", spec.name, spec.vehicle, name_));
    // A fault added live starts from now: trigger times are from now.
    if (spec.trigger.after_event.empty() && !spec.trigger.when) spec.trigger.at_s += t_now;
    try {
      ids.push_back(faults_->add(spec, t_now));
    } catch (const std::invalid_argument& e) {
      throw ControlError(e.what());
    }
  }
  nlohmann::ordered_json reply{{"ids", ids}, {"t_sim_s", t_now}};
  if (!name_.empty()) reply["vehicle"] = name_;
  return reply;
}

nlohmann::ordered_json VehicleRunner::cmd_clear_fault(const nlohmann::json& args) {
  const double t_now = simulation().state().time_s;
  if (args.contains("all") && args["all"] == true) return {{"cleared", faults_->clear_all(t_now)}};
  if (args.contains("id") && args["id"].is_string()) {
    // By name: every fault of that name.
    int n = 0;
    for (const auto& e : faults_->faults())
      if (e.spec.name == args["id"].get<std::string>()) n += faults_->clear(e.id, t_now) ? 1 : 0;
    if (n == 0) throw ControlError(fmt::format("no fault named '{}' (see `faults`)", args["id"].get<std::string>()));
    return {{"cleared", n}};
  }
  if (!args.contains("id") || !args["id"].is_number_integer())
    throw ControlError("clear-fault takes {\"id\": N}, {\"id\": \"NAME\"} or {\"all\": true}");
  const int id = args["id"].get<int>();
  if (!faults_->clear(id, t_now)) throw ControlError(fmt::format("no fault with id {} (see `faults`)", id));
  return {{"cleared", 1}};
}

// environment.current_ned_m_s, validated by the caller's shape check here.
nlohmann::ordered_json VehicleRunner::cmd_set_current(const nlohmann::json& value) {
  if (!value.is_array() || value.size() != 3 || !value[0].is_number() || !value[1].is_number() || !value[2].is_number())
    throw ControlError("environment.current_ned_m_s takes [north, east, down] in m/s");
  const sim::Vector3 c(value[0].get<double>(), value[1].get<double>(), value[2].get<double>());
  if (!(c.norm() <= kMaxWaterCurrent_m_s))
    throw ControlError(fmt::format("a current above {} m/s is not water the LAUV can be in", kMaxWaterCurrent_m_s));
  water_current_ned_m_s_ = c;  // from the next step on
  logs_->event(simulation().state().time_s, "bridge", "set", fmt::format("environment.current_ned_m_s [{}, {}, {}]", c.x(), c.y(), c.z()));
  return {{"key", "environment.current_ned_m_s"}, {"value", value}};
}

}  // namespace lauv::bridge
