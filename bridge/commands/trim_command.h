#pragma once

#include <CLI/CLI.hpp>

namespace lauv::bridge {
// `lauv-hil trim`: the paper's vertical-plane equilibrium (Tables I and II).
void add_trim_command(CLI::App& app, int& exit_code);
}  // namespace lauv::bridge
