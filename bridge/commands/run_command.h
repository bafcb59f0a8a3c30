#pragma once

#include <CLI/CLI.hpp>

namespace lauv::bridge {
// `lauv-hil run`: be the vehicle's hardware on a CAN bus.
void add_run_command(CLI::App& app, int& exit_code);
}  // namespace lauv::bridge
