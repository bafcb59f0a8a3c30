// Waiting for facts instead of sleeping a fixed time: a real-time test on a loaded host asks
// the running daemon (its control socket, its logs, its frames) whether something has
// happened, with a generous timeout, and only then asserts.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace lauv::test {

class TestCanSocket;

// Generous defaults: far above anything a loaded 2-core host needs, far below ctest's limit.
inline constexpr double kFactTimeout_s = 20.0;

// `lauv-hil ctl --run-dir RUN --json COMMAND`'s result object (null while the daemon does not
// answer yet, e.g. before its socket exists).
nlohmann::json ctl_result(const std::string& run_dir, const std::string& command);
// Polls until pred() holds or timeout_s passes; returns the last pred().
bool wait_until(const std::function<bool()>& pred, double timeout_s = kFactTimeout_s, double poll_s = 0.05);
// Until the daemon's virtual time (ctl status t_sim_s) has reached t_sim_s: e.g. a twin's boot
// is over (its boot time is virtual time).
bool wait_for_sim_time(const std::string& run_dir, double t_sim_s, double timeout_s = kFactTimeout_s);
// Until the file holds `text` (a log line, an event).
bool wait_for_text(const std::string& path, const std::string& text, double timeout_s = kFactTimeout_s);
// Until the daemon's virtual time has advanced by at least dt_s from now (e.g. two steps: a
// change made through the control socket has taken effect in a step).
bool wait_for_sim_time_to_advance(const std::string& run_dir, double dt_s, double timeout_s = kFactTimeout_s);
// Until a heartbeat frame with this ID says State = Operational (byte 0 == 1, can-defs/lauv.dbc).
bool wait_for_operational(TestCanSocket& bus, std::uint32_t heartbeat_id, double timeout_s = kFactTimeout_s);

}  // namespace lauv::test
