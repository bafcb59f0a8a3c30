// The options `run` and `replay` share: where the logs go, how long, the fault scenarios, the
// control socket, and the pacing (--speedup, --rt). Declared once so both commands spell,
// check and apply them alike.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "config/world_config.h"
#include "runtime/hil_runner.h"

namespace lauv::bridge {

struct DaemonArgs {
  std::string log_dir;
  bool overwrite = false;
  std::string pcap;
  double duration_s = 0.0;
  bool quiet = false;
  std::vector<std::string> scenarios;
  std::string control_socket;
  std::string control_tcp;
  std::string web;  // [HOST:]PORT
  bool web_allow_remote = false;
  double log_max_mb = 0.0;  // 0: the traffic logs grow without bound
  int log_keep = 4;
};

struct PacingArgs {
  double speedup = 1.0;
  bool rt = false;  // SCHED_FIFO and mlockall
  int rt_priority = 80;
  std::optional<int> cpu;
};

// duration_note / scenario_note: what the command adds to those options' help ("" for none).
void add_daemon_options(CLI::App& cmd, DaemonArgs& args, const std::string& duration_note, const std::string& scenario_note);
void apply_daemon_options(const DaemonArgs& args, RunOptions& run);
// Returns --speedup (run: it excludes --fast).
CLI::Option* add_pacing_options(CLI::App& cmd, PacingArgs& args);
// Throws CLI::ValidationError when --speedup > 1 meets a real UART of a vehicle (its baud rate
// is in wall time).
void apply_pacing_options(const PacingArgs& args, const WorldConfig& world, RunOptions& run);

}  // namespace lauv::bridge
