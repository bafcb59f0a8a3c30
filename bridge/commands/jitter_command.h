#pragma once

#include <CLI/CLI.hpp>

namespace lauv::bridge {
// `lauv-hil jitter`: timing jitter of a candump capture, or of the bridge's own timing file.
void add_jitter_command(CLI::App& app, int& exit_code);
}  // namespace lauv::bridge
