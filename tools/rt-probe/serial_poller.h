// A 3DM-GX3 driver that only polls: CC (one byte) at a fixed rate, each poll at a random
// phase inside the first `phase_spread_s` of its period (uniform, so the polls fall at every
// phase of the daemon's physics step), stamping the write and the first and last byte of
// the 79-byte reply with CLOCK_MONOTONIC. Like a driver, it never has two polls out: a
// period whose poll time comes while the previous reply is still arriving is skipped.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace lauv::rt_probe {

struct SerialPollSettings {
  std::string tty;                 // the AHRS pty (serial.tty_dir/ahrs)
  int baud = 115200;
  double rate_hz = 50.0;
  double phase_spread_s = 0.01;    // the daemon's step (simulation.step_s)
  double duration_s = 10.0;
  double reply_timeout_s = 0.1;    // a poll unanswered this long is a timeout
  double boot_timeout_s = 15.0;    // until the first whole CC reply (the twin boots, then answers)
  double device_latency_s = 0.0;   // serial.devices.ahrs.reply_latency_s: subtracted from the first byte
  std::uint64_t seed = 1;
};

// Runs the poller; returns the report (counts, first-byte and whole-reply latency, rate).
// Throws std::runtime_error when the tty never appears or the twin never answers.
nlohmann::ordered_json run_serial_poller(const SerialPollSettings& settings);

}  // namespace lauv::rt_probe
