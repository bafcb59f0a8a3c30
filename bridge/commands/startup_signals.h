// The daemon's start (config, scenarios, a replayed log) before its runner listens for signals:
// SIGINT, SIGTERM or SIGHUP then is a clean stop too, exit status 0 and a line saying so, not
// death by the signal. Nothing is written yet at that point, so there is nothing to flush.
#pragma once

namespace lauv::bridge {

// From here until the runner's own signal handling replaces it (boost::asio::signal_set).
void stop_cleanly_on_signals_while_starting(const char* command);

}  // namespace lauv::bridge
