// The control socket's commands, as the runner carries them out (on its own thread, between
// steps): a table of handlers, one per command of control_commands().
#include <algorithm>
#include <filesystem>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "config/config_error.h"
#include "control/control_protocol.h"
#include "control/loopback_address.h"
#include "logging/log_text.h"
#include "faults/scenario_loader.h"
#include "hil_runner.h"

namespace lauv::bridge {

const std::vector<HilRunner::ControlCommandEntry>& HilRunner::command_table() {
  // The handlers; control_commands() (control/control_protocol.cpp) has each one's help and
  // arguments, and the runner checks at start that both tables name the same commands.
  static const std::vector<ControlCommandEntry> table{
      {"status", &HilRunner::cmd_status},       {"timing", &HilRunner::cmd_timing},
      {"devices", &HilRunner::cmd_devices},     {"links", &HilRunner::cmd_links},
      {"faults", &HilRunner::cmd_faults},       {"add-fault", &HilRunner::cmd_add_fault},
      {"clear-fault", &HilRunner::cmd_clear_fault}, {"pause", &HilRunner::cmd_pause},
      {"resume", &HilRunner::cmd_resume},       {"set", &HilRunner::cmd_set},
  };
  return table;
}

void HilRunner::check_command_table() {
  for (const auto& info : control_commands()) {
    if (info.name == "help") continue;  // answered by the control session itself
    const auto& table = command_table();
    if (std::none_of(table.begin(), table.end(), [&](const ControlCommandEntry& e) { return info.name == e.name; }))
      throw std::logic_error(fmt::format("control command '{}' has no handler", info.name));
  }
  for (const auto& entry : command_table())
    if (!is_control_command(entry.name)) throw std::logic_error(fmt::format("handler '{}' is not a control command", entry.name));
}

nlohmann::ordered_json HilRunner::handle(const std::string& command, const nlohmann::json& args) {
  for (const auto& entry : command_table())
    if (command == entry.name) return (this->*entry.handler)(args);
  throw ControlError(fmt::format("unknown command '{}'", command));
}

nlohmann::ordered_json HilRunner::cmd_status(const nlohmann::json&) { return status_json(); }
nlohmann::ordered_json HilRunner::cmd_timing(const nlohmann::json&) { return timing_json(); }

nlohmann::ordered_json HilRunner::cmd_devices(const nlohmann::json&) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& runtime : runtimes_) runtime->devices_json(list);
  return {{"devices", list}};
}

nlohmann::ordered_json HilRunner::cmd_links(const nlohmann::json&) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& runtime : runtimes_) runtime->links_json(list);
  return {{"links", list}};
}

nlohmann::ordered_json HilRunner::cmd_faults(const nlohmann::json&) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& e : faults_->faults())
    list.push_back({{"id", e.id},
                    {"name", log_text(e.spec.name)},
                    {"kind", to_string(e.spec.kind)},
                    {"state", to_string(e.state)},
                    {"activations", e.activations},
                    {"frames_touched", e.frames_touched},
                    {"description", log_text(faults_->describe(e))},
                    {"origin", log_text(e.spec.origin)}});
  return {{"t_sim_s", simulation_.state().time_s}, {"faults", list}};
}

nlohmann::ordered_json HilRunner::cmd_add_fault(const nlohmann::json& args) {
  const double t_now = simulation_.state().time_s;
  const bool one = args.contains("fault"), many = args.contains("faults");
  if (one == many) throw ControlError("add-fault takes args {\"fault\": {...}} or {\"faults\": [...]}");
  const nlohmann::json& body = one ? args["fault"] : args["faults"];
  if (one ? !body.is_object() : !body.is_array()) throw ControlError(one ? "\"fault\" must be an object" : "\"faults\" must be a list");
  std::vector<FaultSpec> specs;
  try {
    specs = parse_faults(YAML::Load(body.dump()), "control socket", dbc_);  // JSON is YAML: one parser
  } catch (const ConfigError& e) {
    throw ControlError(e.what());
  }
  nlohmann::ordered_json ids = nlohmann::ordered_json::array();
  for (auto& spec : specs) {
    // A fault added live starts from now: trigger times are from now.
    if (spec.trigger.after_event.empty() && !spec.trigger.when) spec.trigger.at_s += t_now;
    try {
      ids.push_back(faults_->add(spec, t_now));
    } catch (const std::invalid_argument& e) {
      throw ControlError(e.what());
    }
  }
  return {{"ids", ids}, {"t_sim_s", t_now}};
}

nlohmann::ordered_json HilRunner::cmd_clear_fault(const nlohmann::json& args) {
  const double t_now = simulation_.state().time_s;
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

nlohmann::ordered_json HilRunner::cmd_pause(const nlohmann::json&) {
  set_paused(true);
  return {{"paused", paused_}, {"t_sim_s", simulation_.state().time_s}};
}

nlohmann::ordered_json HilRunner::cmd_resume(const nlohmann::json&) {
  set_paused(false);
  return {{"paused", paused_}, {"t_sim_s", simulation_.state().time_s}};
}

nlohmann::ordered_json HilRunner::cmd_set(const nlohmann::json& args) {
  const double t_now = simulation_.state().time_s;
  if (!args.contains("key") || !args["key"].is_string()) throw ControlError("set takes {\"key\": NAME, \"value\": VALUE}");
  const std::string key = args["key"].get<std::string>();
  const nlohmann::json value = args.contains("value") ? args["value"] : nlohmann::json();
  if (key == "environment.current_ned_m_s") {
    if (!value.is_array() || value.size() != 3 || !value[0].is_number() || !value[1].is_number() || !value[2].is_number())
      throw ControlError("environment.current_ned_m_s takes [north, east, down] in m/s");
    const sim::Vector3 c(value[0].get<double>(), value[1].get<double>(), value[2].get<double>());
    if (!(c.norm() <= kMaxWaterCurrent_m_s))
      throw ControlError(fmt::format("a current above {} m/s is not water the LAUV can be in", kMaxWaterCurrent_m_s));
    simulation_.set_current_ned(c);
    logs_->event(t_now, "bridge", "set", fmt::format("environment.current_ned_m_s [{}, {}, {}]", c.x(), c.y(), c.z()));
    return {{"key", key}, {"value", value}};
  }
  if (key == "status_period_s") {
    if (!value.is_number() || value.get<double>() < 0.05 || value.get<double>() > 3600.0)
      throw ControlError("status_period_s takes a number in [0.05, 3600]");
    options_.status_period_s = value.get<double>();
    return {{"key", key}, {"value", value}};
  }
  throw ControlError(fmt::format("unknown key '{}' (settable: environment.current_ned_m_s, status_period_s)", key));
}

void HilRunner::set_paused(bool paused) {
  if (paused == paused_) return;
  paused_ = paused;
  logs_->event(simulation_.state().time_s, "bridge", paused ? "paused" : "resumed", "");
  if (!options_.realtime) return;
  if (paused) {
    clock_.pause();
    timer_.cancel();
  } else {
    clock_.resume();
    timer_.arm(earliest_deadline_s());
  }
}

void HilRunner::open_control() {
  if (options_.control_socket == "none" && options_.control_tcp.empty()) return;
  control_ = std::make_unique<ControlServer>(io_, *this);
  if (options_.control_socket != "none") {
    const std::string path = options_.control_socket.empty() ? logs_->folder() + "/control.sock" : options_.control_socket;
    if (const auto error = control_->listen_unix(path)) {
      // The run matters more than its remote control: say so and go on.
      fmt::print(stderr, "lauv-hil: no control socket: {}\n", *error);
      logs_->event(0.0, "bridge", "control_error", *error);
    } else if (!options_.quiet) {
      fmt::print(stderr, "lauv-hil: control socket {} (lauv-hil ctl --socket {} status)\n", path, path);
    }
  }
  if (!options_.control_tcp.empty()) {
    const HostPort where = parse_host_port(options_.control_tcp);
    if (!where.error.empty()) throw std::runtime_error("--control-tcp: " + where.error);
    if (const auto error = control_->listen_tcp(where.host, where.port)) throw std::runtime_error("control TCP: " + *error);
    const std::string endpoint = where.host.find(':') != std::string::npos
                                     ? fmt::format("[{}]:{}", where.host, control_->tcp_port())
                                     : fmt::format("{}:{}", where.host, control_->tcp_port());
    // A port picked by the kernel (0) is printed even with --quiet: nobody could reach it otherwise.
    if (!options_.quiet || where.port == 0) fmt::print(stderr, "lauv-hil: control on tcp {}\n", endpoint);
    logs_->event(0.0, "bridge", "control_tcp", endpoint);
  }
  // runs/latest -> this run, so `lauv-hil ctl` finds the newest daemon without options.
  if (options_.log_dir.empty()) {
    const std::filesystem::path folder(logs_->folder());
    const auto latest = folder.parent_path() / "latest";
    std::error_code ec;
    std::filesystem::remove(latest, ec);
    std::filesystem::create_directory_symlink(folder.filename(), latest, ec);
  }
}

}  // namespace lauv::bridge
