// What a run says about itself: the status line (one vehicle in full, a world compactly),
// the write-failure reports, and the summaries written at its end.
#include <unistd.h>

#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "angle_units.h"
#include "hil_runner.h"
#include "logging/log_text.h"
#include "runtime/terminal_line.h"

namespace lauv::bridge {

namespace {
using sim::kDegPerRad;
}

void HilRunner::print_status(bool final_line) {
  if (options_.quiet) return;  // services: nothing but errors on stderr
  const double t = now_s();
  const double wall = clock_.real_elapsed_s();
  const WorldRunInfo info = run_info();
  std::string vehicles;
  if (!is_world()) {
    vehicles = vehicles_.front()->status_text(vehicles_.front()->totals(), info);
  } else {
    // Compact: the first few vehicles on the line, the rest counted (ctl status lists them all).
    constexpr std::size_t kVehiclesOnTheLine = 4;
    for (const auto& v : vehicles_) {
      if (&v - &vehicles_.front() == static_cast<std::ptrdiff_t>(kVehiclesOnTheLine) && vehicles_.size() > kVehiclesOnTheLine + 1) {
        vehicles += fmt::format(" | +{} more (ctl status)", vehicles_.size() - kVehiclesOnTheLine);
        break;
      }
      const auto& s = v->simulation().state();
      vehicles += fmt::format("{}{} {:.1f} m {:.2f} m/s {:.0f} deg {}", vehicles.empty() ? "" : " | ", v->name(), s.depth_m(), s.nu(0),
                              s.euler.psi_rad * kDegPerRad, v->link_status(v->totals()));
    }
  }
  const StepTimingRecorder& timing = vehicles_.front()->step_timing();
  const std::string line = fmt::format(
      "t {:7.2f} s  rtf {:5.2f}  {}  late p99 {:.2f} ms  overruns {}{}", t, wall > 0 ? t / wall : 0.0, vehicles,
      timing.step_lateness().quantile_s(0.99) * 1e3, timing.overruns(),
      log_write_failures().empty() ? std::string() : fmt::format("  LOG WRITE ERRORS {}", log_write_failures().size()));
  // In place on a terminal that can, cut to its width (a narrow window keeps one row); the
  // last one whole, and every one whole on a pipe, a file or TERM=dumb.
  const TerminalStyle style = stderr_style();
  if (style.in_place && !final_line) {
    fmt::print(stderr, "\r{}\033[K", fit_to_width(line, style.columns));
  } else {
    fmt::print(stderr, "{}{}\n", clear_status_prefix(style), line);
  }
  std::fflush(stderr);
}

// Each vehicle's summary.json (in its folder), and in a world the world's (vehicles, contacts,
// pings between vehicles).
void HilRunner::write_summaries() {
  const WorldRunInfo info = run_info();
  try {
    for (auto& v : vehicles_) {
      nlohmann::ordered_json world_part = nlohmann::ordered_json::object();
      if (is_world()) world_part["world"] = {{"file", log_text(world_config_.file)}, {"vehicles", vehicles_.size()}};
      world_part["physics_solver_messages"] = solver_messages_.count();
      if (web_) world_part["web"] = web_status_json();
      v->write_summary(info, world_part);
    }
    if (is_world()) {
      nlohmann::ordered_json j;
      j["world"] = log_text(world_config_.file);
      j["t_sim_s"] = now_s();
      j["mode"] = options_.realtime ? "realtime" : "fast";
      j["steps"] = steps_done_;
      j["wall_s"] = clock_.real_elapsed_s();
      j["max_step_lateness_s"] = max_lateness_s_;
      j["contacts_started"] = contacts_.contacts_started();
      j["physics_solver_messages"] = solver_messages_.count();
      j["pings_between_vehicles"] = acoustics_.pings_delivered();
      nlohmann::ordered_json list = nlohmann::ordered_json::array();
      for (const auto& v : vehicles_) {
        const auto& s = v->simulation().state();
        list.push_back({{"name", v->name()},
                        {"folder", v->logs().folder()},
                        {"north_m", s.position_ned_m.x()},
                        {"east_m", s.position_ned_m.y()},
                        {"depth_m", s.depth_m()},
                        {"heading_deg", s.euler.psi_rad * kDegPerRad}});
      }
      j["vehicles"] = list;
      nlohmann::ordered_json write_errors = nlohmann::ordered_json::array();
      for (const auto& f : log_write_failures()) write_errors.push_back(log_text(f.message));
      j["log_write_errors"] = write_errors;
      write_whole_file(folder_ + "/summary.json", json_text(j, 2) + "\n");
    }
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
    fmt::print(stderr, "{}lauv-hil: error: {}\n", clear_status_prefix(stderr_style()), log_text(message));
    event_all(now_s(), "log_write_error", message);
  }
  // Lines dropped because the log writer's queue was full (counted in summary.json).
  const auto dropped = log_lines_dropped();
  for (; reported_dropping_logs_ < dropped.size(); ++reported_dropping_logs_) {
    const std::string message = fmt::format("{}: the log writer's queue is full ({} bytes), lines dropped (counted in summary.json)",
                                            dropped[reported_dropping_logs_].path, default_log_writer().queue_cap_bytes());
    fmt::print(stderr, "{}lauv-hil: warning: {}\n", clear_status_prefix(stderr_style()), log_text(message));
    event_all(now_s(), "log_lines_dropped", message);
  }
}

}  // namespace lauv::bridge
