#pragma once

#include <CLI/CLI.hpp>

namespace lauv::bridge {
// `lauv-hil sim`: the full 6-DOF model in fast mode with fixed (or scheduled) actuation.
void add_sim_command(CLI::App& app, int& exit_code);
}  // namespace lauv::bridge
