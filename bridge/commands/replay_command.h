#pragma once

#include <CLI/CLI.hpp>

namespace lauv::bridge {
// `lauv-hil replay CAN.LOG --nodes MCU,...`: restbus replay, the recorded frames of some DBC
// nodes on the bus at their times while the twins of the others run live.
void add_replay_command(CLI::App& app, int& exit_code);
}  // namespace lauv::bridge
