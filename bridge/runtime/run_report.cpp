// What a run says about itself: the status line, `ctl status` and `ctl timing`, and the
// files written at its end (summary.json, timing.json/csv).
#include <unistd.h>

#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hil_runner.h"
#include "logging/log_text.h"
#include "timing/timing_report.h"

namespace lauv::bridge {

namespace {
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
}

StatusTotals HilRunner::totals() const {
  StatusTotals t;
  for (const auto& runtime : runtimes_) runtime->add_totals(t);
  return t;
}

std::string HilRunner::link_status(const StatusTotals& t) const {
  if (t.has_can)
    return std::string(t.can_up ? "can up" : "can DOWN") + (t.can_state.empty() || t.can_state == "ERROR-ACTIVE" ? "" : " " + t.can_state);
  return fmt::format("serial {} B in {} B out", t.serial_bytes_in, t.serial_bytes_out);
}

void HilRunner::print_status(bool final_line) {
  if (options_.quiet && !final_line) return;
  const auto& s = simulation_.state();
  const StatusTotals t = totals();
  const double wall = clock_.real_elapsed_s();
  const std::string line = fmt::format(
      "t {:7.2f} s  rtf {:5.2f}  depth {:6.2f} m  speed {:4.2f} m/s  heading {:6.1f} deg  pitch {:6.1f} deg  "
      "rx {} tx {}  bad {}  link {}  late p99 {:.2f} ms  overruns {}{}",
      s.time_s, wall > 0 ? s.time_s / wall : 0.0, s.depth_m(), s.nu(0), s.euler.psi_rad * kDegPerRad,
      s.euler.theta_rad * kDegPerRad, t.rx_frames, t.tx_frames, t.bad_frames, link_status(t),
      step_timing_.step_lateness().quantile_s(0.99) * 1e3, step_timing_.overruns(),
      log_write_failures().empty() ? std::string() : fmt::format("  LOG WRITE ERRORS {}", log_write_failures().size()));
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  if (tty && !final_line) {
    fmt::print(stderr, "\r{}\033[K", line);
  } else {
    fmt::print(stderr, "{}{}\n", tty ? "\r" : "", line);
  }
  std::fflush(stderr);
}

nlohmann::ordered_json HilRunner::status_json() const {
  const auto& s = simulation_.state();
  const StatusTotals t = totals();
  int active = 0;
  for (const auto& f : faults_->faults()) active += f.state == FaultState::kActive ? 1 : 0;
  const double wall = clock_.real_elapsed_s();
  return {{"t_sim_s", s.time_s},
          {"mode", options_.realtime ? "realtime" : "fast"},
          {"speedup", clock_.speedup()},
          {"paused", paused_},
          {"real_time_factor", wall > 0 ? s.time_s / wall : 0.0},
          {"seed", config_.simulation.seed},
          {"run_folder", logs_->folder()},
          {"depth_m", s.depth_m()},
          {"speed_m_s", s.nu(0)},
          {"heading_deg", s.euler.psi_rad * kDegPerRad},
          {"pitch_deg", s.euler.theta_rad * kDegPerRad},
          {"roll_deg", s.euler.phi_rad * kDegPerRad},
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
          {"faults_total", faults_->faults().size()}};
}

nlohmann::ordered_json HilRunner::timing_json() const {
  // Every metric's statistics and the counters (overruns, missed deadlines, catch-up run
  // lengths), as in timing.json without the buckets.
  nlohmann::ordered_json j;
  for (const auto& [name, h] : step_timing_.metrics()) j[name] = StepTimingRecorder::stats_json(*h);
  j["max_step_lateness_s"] = max_lateness_s_;
  j["steps"] = steps_done_;
  j["counters"] = step_timing_.counters_json();
  j["realtime_applied"] = rt_outcome_.applied;
  j["realtime_warnings"] = rt_outcome_.warnings;
  return j;
}

void HilRunner::write_summary() {
  nlohmann::ordered_json j;
  const auto& s = simulation_.state();
  j["t_sim_s"] = s.time_s;
  j["mode"] = options_.realtime ? "realtime" : "fast";
  j["speedup"] = clock_.speedup();
  j["steps"] = steps_done_;
  j["max_step_lateness_s"] = max_lateness_s_;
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
  try {
    write_whole_file(logs_->folder() + "/summary.json", json_text(j, 2) + "\n");
  } catch (const std::exception&) {
    report_log_write_failures();
  }
}

// New log write failures since the last call: on stderr (naming the file), as an event, and
// the run ends with exit status 1. The status line and summary.json count them.
void HilRunner::report_log_write_failures() {
  const auto& failures = log_write_failures();
  for (; reported_write_failures_ < failures.size(); ++reported_write_failures_) {
    const std::string& message = failures[reported_write_failures_].message;
    fmt::print(stderr, "{}lauv-hil: error: {}\n", ::isatty(STDERR_FILENO) != 0 ? "\r\033[K" : "", log_text(message));
    logs_->event(simulation_.state().time_s, "bridge", "log_write_error", message);
  }
  // Lines dropped because the log writer's queue was full (counted in summary.json).
  const auto dropped = log_lines_dropped();
  for (; reported_dropping_logs_ < dropped.size(); ++reported_dropping_logs_) {
    const std::string message = fmt::format("{}: the log writer's queue is full ({} bytes), lines dropped (counted in summary.json)",
                                            dropped[reported_dropping_logs_].path, default_log_writer().queue_cap_bytes());
    fmt::print(stderr, "{}lauv-hil: warning: {}\n", ::isatty(STDERR_FILENO) != 0 ? "\r\033[K" : "", log_text(message));
    logs_->event(simulation_.state().time_s, "bridge", "log_lines_dropped", message);
  }
}

// timing.json / timing.csv in the run folder (read by `lauv-hil jitter`).
void HilRunner::write_timing() {
  nlohmann::ordered_json counters = step_timing_.counters_json();
  counters["mode"] = options_.realtime ? "realtime" : "fast";
  counters["t_sim_s"] = simulation_.state().time_s;
  counters["max_step_lateness_s"] = max_lateness_s_;
  counters["realtime_applied"] = rt_outcome_.applied;
  counters["realtime_warnings"] = rt_outcome_.warnings;
  try {
    write_timing_files(logs_->folder(), step_timing_.metrics(), counters);
  } catch (const std::exception& e) {
    // A write failure is reported with the others (and fails the run); anything else here.
    if (log_write_failures().empty()) fmt::print(stderr, "lauv-hil: no timing files: {}\n", e.what());
  }
}

}  // namespace lauv::bridge
