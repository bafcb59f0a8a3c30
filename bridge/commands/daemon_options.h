// The options `run` and `replay` share: where the logs go, how long, the fault scenarios and
// the control socket. Declared once so both commands spell, check and apply them alike.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "runtime/hil_runner.h"

namespace lauv::bridge {

struct DaemonArgs {
  std::string log_dir;
  std::string pcap;
  double duration_s = 0.0;
  bool quiet = false;
  std::vector<std::string> scenarios;
  std::string control_socket;
  std::string control_tcp;
};

// duration_note / scenario_note: what the command adds to those options' help ("" for none).
void add_daemon_options(CLI::App& cmd, DaemonArgs& args, const std::string& duration_note, const std::string& scenario_note);
void apply_daemon_options(const DaemonArgs& args, RunOptions& run);

}  // namespace lauv::bridge
