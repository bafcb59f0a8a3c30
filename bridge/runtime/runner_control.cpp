// The control socket's commands, as the runner carries them out (on its own thread, between
// steps): status, devices, links, faults, add-fault, clear-fault, pause, resume, set, timing.
#include <filesystem>
#include <numbers>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "config/config_error.h"
#include "control/loopback_address.h"
#include "devices/device_registry.h"
#include "logging/log_text.h"
#include "faults/scenario_loader.h"
#include "hil_runner.h"

namespace lauv::bridge {

namespace {
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
}  // namespace

nlohmann::ordered_json HilRunner::status_json() const {
  const auto& s = simulation_.state();
  std::uint64_t bad = bus_.unknown_from_obc;
  for (const auto& t : twins_) bad += t->counters().bad_frames();
  int active = 0;
  for (const auto& f : faults_->faults()) active += f.state == FaultState::kActive ? 1 : 0;
  const double wall = pacer_.wall_elapsed_s();
  // Every drop in one place (per link in `links`).
  std::uint64_t serial_rx_lost = 0, serial_tx_lost = 0;
  for (const auto& p : serial_ports_) {
    const SerialPortCounters pc = p->counters();
    serial_rx_lost += pc.rx_overrun_bytes;
    serial_tx_lost += pc.tx_overflow_bytes + pc.delayed_dropped_bytes + p->link().counters().bytes_dropped;
  }
  return {{"t_sim_s", s.time_s},
          {"mode", options_.realtime ? "realtime" : "fast"},
          {"paused", paused_},
          {"real_time_factor", wall > 0 ? s.time_s / wall : 0.0},
          {"seed", config_.simulation.seed},
          {"run_folder", logs_->folder()},
          {"depth_m", s.depth_m()},
          {"speed_m_s", s.nu(0)},
          {"heading_deg", s.euler.psi_rad * kDegPerRad},
          {"pitch_deg", s.euler.theta_rad * kDegPerRad},
          {"roll_deg", s.euler.phi_rad * kDegPerRad},
          {"rx_frames", bus_.rx_frames},
          {"tx_frames", bus_.tx_frames},
          {"bad_frames", bad},
          {"link", link_status()},
          {"rx_kernel_overflow", link_ ? link_->counters().rx_kernel_overflow : 0},
          {"tx_dropped", (link_ ? link_->counters().tx_dropped : 0) + bus_.tx_queue_overflow + bus_.injections_clamped},
          {"serial_rx_lost_bytes", serial_rx_lost},
          {"serial_tx_lost_bytes", serial_tx_lost},
          {"events_suppressed", device_events_->suppressed()},
          {"faults_active", active},
          {"faults_total", faults_->faults().size()}};
}

nlohmann::ordered_json HilRunner::timing_json() const {
  // issue 6 (timing): every metric's statistics and the counters (overruns, missed
  // deadlines, catch-up run lengths), as in timing.json without the buckets.
  nlohmann::ordered_json j;
  for (const auto& [name, h] : step_timing_.metrics()) j[name] = StepTimingRecorder::stats_json(*h);
  j["max_step_lateness_s"] = max_lateness_s_;
  j["steps"] = steps_done_;
  j["counters"] = step_timing_.counters_json();
  j["realtime_applied"] = rt_outcome_.applied;
  j["realtime_warnings"] = rt_outcome_.warnings;
  return j;
}

nlohmann::ordered_json HilRunner::handle(const std::string& command, const nlohmann::json& args) {
  const double t_now = simulation_.state().time_s;
  if (command == "status") return status_json();
  if (command == "timing") return timing_json();
  if (command == "devices") {
    // One row per wired twin, by its device-registry id (can/ahrs, serial/ahrs).
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const auto& t : twins_) {
      const auto& c = t->counters();
      list.push_back({{"id", can_device_id(*t)},
                      {"bus", "can"},
                      {"state", t->state() == shim::NodeState::kOperational ? "operational"
                                : t->state() == shim::NodeState::kBooting   ? "booting"
                                                                            : "error"},
                      {"link", link_ ? fmt::format("{} {}", link_->interface(), link_->up() ? "up" : "down") : "none"},
                      {"name", t->name()},
                      {"node", t->node()},
                      {"frames_in", c.frames_in},
                      {"frames_out", c.frames_out},
                      {"bad_frames", c.bad_frames()}});
    }
    for (const auto& p : serial_ports_) {
      const auto& c = p->twin().counters();
      // Serial twins have no health state machine of their own: answering once a request was valid.
      list.push_back({{"id", serial_device_id(p->twin())},
                      {"bus", "serial"},
                      {"state", c.requests > 0 ? "answering" : "waiting"},
                      {"link", p->link().describe()},
                      {"name", p->twin().name()},
                      {"requests", c.requests},
                      {"bad_requests", c.bad_requests}});
    }
    return {{"devices", list}};
  }
  if (command == "links") {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    if (link_) {
      const auto& c = link_->counters();
      list.push_back({{"name", "can"},
                      {"interface", link_->interface()},
                      {"up", link_->up()},
                      {"rx_frames", bus_.rx_frames},
                      {"tx_frames", bus_.tx_frames},
                      {"tx_dropped", c.tx_dropped},
                      {"link_losses", c.link_losses},
                      {"rx_errors", c.rx_errors},
                      {"rx_kernel_overflow", c.rx_kernel_overflow},
                      {"rx_budget_deferrals", c.rx_budget_deferrals},
                      {"tx_queue_overflow", bus_.tx_queue_overflow},
                      {"injections_clamped", bus_.injections_clamped}});
    }
    for (const auto& p : serial_ports_) {
      const auto& c = p->link().counters();
      const SerialPortCounters pc = p->counters();
      list.push_back({{"name", p->twin().name()},
                      {"link", p->link().describe()},
                      {"bytes_in", c.bytes_in},
                      {"bytes_out", c.bytes_out},
                      {"bytes_dropped", c.bytes_dropped},
                      {"rx_overrun_bytes", pc.rx_overrun_bytes},
                      {"rx_deferred_steps", pc.rx_deferred_steps},
                      {"rx_buffer_max_bytes", pc.rx_buffer_max_bytes},
                      {"tx_overflow_bytes", pc.tx_overflow_bytes},
                      {"tx_overflow_blocks", pc.tx_overflow_blocks},
                      {"tx_queue_max_bytes", pc.tx_queue_max_bytes},
                      {"delayed_dropped_bytes", pc.delayed_dropped_bytes}});
    }
    return {{"links", list}};
  }
  if (command == "faults") {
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
    return {{"t_sim_s", t_now}, {"faults", list}};
  }
  if (command == "add-fault") {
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
  if (command == "clear-fault") {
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
  if (command == "pause" || command == "resume") {
    set_paused(command == "pause");
    return {{"paused", paused_}, {"t_sim_s", t_now}};
  }
  if (command == "set") {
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
  throw ControlError(fmt::format("unknown command '{}'", command));
}

void HilRunner::set_paused(bool paused) {
  if (paused == paused_) return;
  paused_ = paused;
  logs_->event(simulation_.state().time_s, "bridge", paused ? "paused" : "resumed", "");
  if (!options_.realtime) return;
  if (paused) {
    pacer_.pause();
    timer_.cancel();
  } else {
    pacer_.resume();
    schedule_wake();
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
