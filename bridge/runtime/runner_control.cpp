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

namespace {
// Commands that change the run: each one's request is an event naming who sent it.
bool is_action(const std::string& command) {
  return command == "add-fault" || command == "clear-fault" || command == "pause" || command == "resume" || command == "set";
}
}  // namespace

nlohmann::ordered_json HilRunner::handle(const std::string& command, const nlohmann::json& args, const std::string& origin) {
  for (const auto& entry : command_table()) {
    if (command != entry.name) continue;
    request_origin_ = origin;
    nlohmann::ordered_json result = (this->*entry.handler)(args);
    // After it was carried out: a refused request (ControlError) changed nothing.
    if (is_action(command)) event_all(now_s(), "control_action", fmt::format("{}: {} {}", log_text(origin), command, log_text(args.dump())));
    return result;
  }
  throw ControlError(fmt::format("unknown command '{}'", command));
}

// The vehicle a command is about: {"vehicle": NAME} (ctl --vehicle NAME); in a world of one
// the only vehicle (a name is then not needed).
VehicleRunner& HilRunner::vehicle_for(const nlohmann::json& args) {
  const bool named = args.is_object() && args.contains("vehicle");
  if (named && !args["vehicle"].is_string()) throw ControlError("\"vehicle\" must be a vehicle's name");
  std::string names;
  for (const auto& v : vehicles_) names += (names.empty() ? "" : ", ") + v->name();
  if (!named) {
    if (vehicles_.size() == 1) return *vehicles_.front();
    throw ControlError(fmt::format("this run has {} vehicles: say which (ctl --vehicle NAME; one of {})", vehicles_.size(), names));
  }
  const std::string name = args["vehicle"].get<std::string>();
  for (auto& v : vehicles_)
    if (v->name() == name || (!is_world() && name.empty())) return *v;
  throw ControlError(is_world() ? fmt::format("no vehicle '{}' (vehicles: {})", log_text(name), names)
                                : fmt::format("no vehicle '{}': this run is one vehicle (--config), not a world", log_text(name)));
}

nlohmann::ordered_json HilRunner::cmd_status(const nlohmann::json& args) {
  const double wall = clock_.real_elapsed_s();
  if (!is_world() || (args.is_object() && args.contains("vehicle"))) {
    nlohmann::ordered_json status = vehicle_for(args).status_json(run_info(), wall);
    if (web_) status["web"] = web_status_json();
    return status;
  }
  // A world without a vehicle named: the world and every vehicle.
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& v : vehicles_) list.push_back(v->status_json(run_info(), wall));
  return {{"world", log_text(world_config_.file)},
          {"t_sim_s", now_s()},
          {"mode", options_.realtime ? "realtime" : "fast"},
          {"paused", paused_},
          {"real_time_factor", wall > 0 ? now_s() / wall : 0.0},
          {"run_folder", folder_},
          {"contacts_started", contacts_.contacts_started()},
          {"pings_between_vehicles", acoustics_.pings_delivered()},
          {"vehicles", list}};
}

nlohmann::ordered_json HilRunner::cmd_timing(const nlohmann::json& args) { return vehicle_for(args).timing_json(run_info()); }
nlohmann::ordered_json HilRunner::cmd_devices(const nlohmann::json& args) { return vehicle_for(args).cmd_devices(args); }
nlohmann::ordered_json HilRunner::cmd_links(const nlohmann::json& args) { return vehicle_for(args).cmd_links(args); }
nlohmann::ordered_json HilRunner::cmd_faults(const nlohmann::json& args) { return vehicle_for(args).cmd_faults(args); }
nlohmann::ordered_json HilRunner::cmd_clear_fault(const nlohmann::json& args) { return vehicle_for(args).cmd_clear_fault(args); }

nlohmann::ordered_json HilRunner::cmd_add_fault(const nlohmann::json& args) {
  // The vehicle from the command, else from the fault's own target.vehicle (one fault).
  if (is_world() && args.is_object() && !args.contains("vehicle") && args.contains("fault") && args["fault"].is_object() &&
      args["fault"].contains("target") && args["fault"]["target"].is_object() && args["fault"]["target"].contains("vehicle")) {
    nlohmann::json routed = args;
    routed["vehicle"] = args["fault"]["target"]["vehicle"];
    return vehicle_for(routed).cmd_add_fault(args, request_origin_);
  }
  return vehicle_for(args).cmd_add_fault(args, request_origin_);
}

nlohmann::ordered_json HilRunner::cmd_pause(const nlohmann::json&) {
  set_paused(true);
  return {{"paused", paused_}, {"t_sim_s", now_s()}};
}

nlohmann::ordered_json HilRunner::cmd_resume(const nlohmann::json&) {
  set_paused(false);
  return {{"paused", paused_}, {"t_sim_s", now_s()}};
}

nlohmann::ordered_json HilRunner::cmd_set(const nlohmann::json& args) {
  if (!args.contains("key") || !args["key"].is_string()) throw ControlError("set takes {\"key\": NAME, \"value\": VALUE}");
  const std::string key = args["key"].get<std::string>();
  const nlohmann::json value = args.contains("value") ? args["value"] : nlohmann::json();
  if (key == "environment.current_ned_m_s") {
    // The water is the world's: every vehicle is in the same current.
    for (auto& v : vehicles_) v->cmd_set_current(value);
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
  event_all(now_s(), paused ? "paused" : "resumed", "");
  if (paused) {
    if (!options_.realtime) return;  // fast mode: the next wake sees paused_ and waits for resume
    clock_.pause();
    timer_.cancel();
  } else {
    if (options_.realtime) clock_.resume();
    arm_next_wake();
  }
}

void HilRunner::open_control() {
  if (options_.control_socket == "none" && options_.control_tcp.empty()) return;
  control_ = std::make_unique<ControlServer>(io_, *this);
  if (options_.control_socket != "none") {
    const std::string path = options_.control_socket.empty() ? folder_ + "/control.sock" : options_.control_socket;
    if (const auto error = control_->listen_unix(path)) {
      // The run matters more than its remote control: say so and go on.
      fmt::print(stderr, "lauv-hil: no control socket: {}\n", *error);
      event_all(0.0, "control_error", *error);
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
    event_all(0.0, "control_tcp", endpoint);
  }
  // runs/latest -> this run, so `lauv-hil ctl` finds the newest daemon without options.
  if (options_.log_dir.empty()) {
    const std::filesystem::path folder(folder_);
    const auto latest = folder.parent_path() / "latest";
    std::error_code ec;
    std::filesystem::remove(latest, ec);
    std::filesystem::create_directory_symlink(folder.filename(), latest, ec);
  }
}

}  // namespace lauv::bridge
