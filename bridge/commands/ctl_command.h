#pragma once

#include <CLI/CLI.hpp>

namespace lauv::bridge {
// `lauv-hil ctl`: talk to a running `lauv-hil run` through its control socket.
void add_ctl_command(CLI::App& app, int& exit_code);
}  // namespace lauv::bridge
