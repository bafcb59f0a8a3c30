// What a vehicle says about itself: its part of the status line, `ctl status` and `ctl
// timing`, and the files written at its end (summary.json, timing.json/csv).
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "angle_units.h"
#include "logging/log_text.h"
#include "timing/timing_report.h"
#include "vehicle_runner.h"

namespace lauv::bridge {

namespace {
using sim::kDegPerRad;
}

StatusTotals VehicleRunner::totals() const {
  StatusTotals t;
  for (const auto& runtime : runtimes_) runtime->add_totals(t);
  return t;
}

std::string VehicleRunner::link_status(const StatusTotals& t) const {
  if (t.has_can)
    return std::string(t.can_up ? "can up" : "can DOWN") + (t.can_state.empty() || t.can_state == "ERROR-ACTIVE" ? "" : " " + t.can_state);
  return fmt::format("serial {} B in {} B out", t.serial_bytes_in, t.serial_bytes_out);
}

std::string VehicleRunner::status_text(const StatusTotals& t, const WorldRunInfo&) const {
  const auto& s = simulation().state();
  return fmt::format("depth {:6.2f} m  speed {:4.2f} m/s  heading {:6.1f} deg  pitch {:6.1f} deg  rx {} tx {}  bad {}  link {}",
                     s.depth_m(), s.nu(0), s.euler.psi_rad * kDegPerRad, s.euler.theta_rad * kDegPerRad, t.rx_frames,
                     t.tx_frames, t.bad_frames, link_status(t));
}

nlohmann::ordered_json VehicleRunner::status_json(const WorldRunInfo& info, double wall) const {
  const auto& s = simulation().state();
  const StatusTotals t = totals();
  int active = 0;
  for (const auto& f : faults_->faults()) active += f.state == FaultState::kActive ? 1 : 0;
  nlohmann::ordered_json j;
  if (!name_.empty()) j["vehicle"] = name_;
  j.update(nlohmann::ordered_json{{"t_sim_s", s.time_s},
                                  {"mode", info.realtime ? "realtime" : "fast"},
                                  {"speedup", info.speedup},
                                  {"paused", info.paused},
                                  {"real_time_factor", wall > 0 ? s.time_s / wall : 0.0},
                                  {"seed", config_.simulation.seed},
                                  {"run_folder", logs_->folder()},
                                  {"depth_m", s.depth_m()},
                                  {"speed_m_s", s.nu(0)},
                                  {"heading_deg", s.euler.psi_rad * kDegPerRad},
                                  {"pitch_deg", s.euler.theta_rad * kDegPerRad},
                                  {"roll_deg", s.euler.phi_rad * kDegPerRad},
                                  {"north_m", s.position_ned_m.x()},
                                  {"east_m", s.position_ned_m.y()},
                                  {"rx_frames", t.rx_frames},
                                  {"tx_frames", t.tx_frames},
                                  {"bad_frames", t.bad_frames},
                                  {"link", link_status(t)},
                                  {"rx_kernel_overflow", t.can_rx_kernel_overflow},
                                  {"tx_dropped", t.can_tx_dropped},
                                  {"tx_retried", t.can_tx_retried},
                                  {"serial_rx_lost_bytes", t.serial_rx_lost_bytes},
                                  {"serial_tx_lost_bytes", t.serial_tx_lost_bytes},
                                  {"events_suppressed", device_events_->suppressed()},
                                  {"faults_active", active},
                                  {"faults_total", faults_->faults().size()}});
  if (can_ != nullptr)
    if (auto replay = can_->replay_status()) j["replay"] = std::move(*replay);
  return j;
}

nlohmann::ordered_json VehicleRunner::timing_json(const WorldRunInfo& info) const {
  // Every metric's statistics and the counters (overruns, missed deadlines, catch-up run
  // lengths), as in timing.json without the buckets.
  nlohmann::ordered_json j;
  for (const auto& [name, h] : step_timing_.metrics()) j[name] = StepTimingRecorder::stats_json(*h);
  j["max_step_lateness_s"] = info.max_lateness_s;
  j["steps"] = info.steps;
  j["counters"] = step_timing_.counters_json();
  j["realtime_applied"] = info.rt.applied;
  j["realtime_warnings"] = info.rt.warnings;
  if (can_ != nullptr) j["can_bus_timing"] = can_->bus_timing_json();
  return j;
}

void VehicleRunner::write_summary(const WorldRunInfo& info, nlohmann::ordered_json world_part) {
  nlohmann::ordered_json j;
  const auto& s = simulation().state();
  if (!name_.empty()) j["vehicle"] = name_;
  j["t_sim_s"] = s.time_s;
  j["mode"] = info.realtime ? "realtime" : "fast";
  j["speedup"] = info.speedup;
  j["steps"] = info.steps;
  j["max_step_lateness_s"] = info.max_lateness_s;
  if (info.realtime) {
    j["clock_steps"] = info.clock_steps;
    j["behind_real_time_warnings"] = info.behind_warnings;
  }
  j["timing"] = nlohmann::ordered_json::object();
  for (const auto& [name, h] : step_timing_.metrics()) j["timing"][name] = StepTimingRecorder::stats_json(*h);
  j["timing_counters"] = step_timing_.counters_json();
  nlohmann::ordered_json faults = nlohmann::ordered_json::array();
  for (const auto& e : faults_->faults())
    faults.push_back({{"id", e.id}, {"name", log_text(e.spec.name)}, {"kind", to_string(e.spec.kind)}, {"state", to_string(e.state)},
                      {"activations", e.activations}, {"frames_touched", e.frames_touched}});
  j["faults"] = faults;
  j["fault_marks"] = fault_marks_->lines();
  j["events_suppressed"] = device_events_->suppressed();  // beyond the rate limit (EventRateLimiter)
  for (const auto& runtime : runtimes_) runtime->summary_json(j);
  for (auto& [key, value] : world_part.items()) j[key] = value;  // contacts and the like, from the world
  // Written last: every failure before it is in here (its own, if any, goes to stderr).
  nlohmann::ordered_json write_errors = nlohmann::ordered_json::array();
  for (const auto& f : log_write_failures()) write_errors.push_back(log_text(f.message));
  j["log_write_errors"] = write_errors;
  // Lines the log writer's full queue dropped, per file; can.log lines too late for its window.
  j["log_lines_dropped"] = nlohmann::ordered_json::object();
  for (const auto& d : log_lines_dropped()) j["log_lines_dropped"][log_text(d.path)] = d.lines;
  j["can_log_out_of_order"] = logs_->can_file().lines_out_of_order();
  if (const CanPcapLog* pcap = logs_->pcap())
    j["pcap"] = {{"path", log_text(pcap->file().path())}, {"packets", pcap->packets()}, {"interfaces", pcap->interfaces().size()}};
  write_whole_file(logs_->folder() + "/summary.json", json_text(j, 2) + "\n");
}

// timing.json / timing.csv in the vehicle's run folder (read by `lauv-hil jitter`).
void VehicleRunner::write_timing(const WorldRunInfo& info) {
  nlohmann::ordered_json counters = step_timing_.counters_json();
  counters["mode"] = info.realtime ? "realtime" : "fast";
  counters["t_sim_s"] = simulation().state().time_s;
  counters["max_step_lateness_s"] = info.max_lateness_s;
  counters["realtime_applied"] = info.rt.applied;
  counters["realtime_warnings"] = info.rt.warnings;
  if (can_ != nullptr) counters["can_bus_timing"] = can_->bus_timing_json();
  try {
    write_timing_files(logs_->folder(), step_timing_.metrics(), counters);
  } catch (const std::exception& e) {
    // A write failure is reported with the others (and fails the run); anything else here.
    if (log_write_failures().empty()) fmt::print(stderr, "lauv-hil: no timing files: {}\n", e.what());
  }
}

}  // namespace lauv::bridge
