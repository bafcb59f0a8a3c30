#pragma once

#include <CLI/CLI.hpp>

namespace lauv::bridge {
// `lauv-hil config`: validate a config file, or print the reference of every key.
void add_config_command(CLI::App& app, int& exit_code);
}  // namespace lauv::bridge
