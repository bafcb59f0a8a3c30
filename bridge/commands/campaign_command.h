#pragma once

#include <CLI/CLI.hpp>

namespace lauv::bridge {
// `lauv-hil campaign plan|run|submit|status|report|rerun|run-job`: campaigns (bridge/campaign/).
void add_campaign_command(CLI::App& app, int& exit_code);
}  // namespace lauv::bridge
