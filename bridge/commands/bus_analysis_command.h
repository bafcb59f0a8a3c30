#pragma once

#include <CLI/CLI.hpp>

namespace lauv::bridge {
// `lauv-hil bus-analysis`: each periodic message's worst-case response time on the CAN bus
// (Davis, Burns, Bril and Lukkien 2007) from the DBC's cycle times, lengths and IDs.
void add_bus_analysis_command(CLI::App& app, int& exit_code);
}  // namespace lauv::bridge
