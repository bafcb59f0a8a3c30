// The on-board computer's command side on a CAN bus, for timing: waits for the fact that
// the motor controller is up (MCU_Heartbeat State = Operational), then sends
// OBC_ThrusterCmd at a fixed rate, each at a random phase inside the first `phase_spread_s`
// of its period (so commands fall at every phase of the daemon's physics step), counter
// and CRC sealed as the DBC says. The daemon's timing.json measures kernel timestamp ->
// effect (command_to_step); this side counts what it sent.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace lauv::rt_probe {

struct CanCommandSettings {
  std::string interface = "vcan0";
  std::string dbc_path;
  double rate_hz = 20.0;
  double phase_spread_s = 0.01;
  double duration_s = 10.0;
  double rpm = 800.0;
  double boot_timeout_s = 20.0;
  std::uint64_t seed = 1;
};

// Throws std::runtime_error when the bus cannot be opened or the MCU never says Operational.
nlohmann::ordered_json run_can_commander(const CanCommandSettings& settings);

}  // namespace lauv::rt_probe
