// LUCL frames (BROOM, SCRTv4) as the on-board driver reads them off its pty: split from a
// stamped byte stream, and one request/reply exchange judged for framing, latency and pacing.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "run_logs.h"
#include "serial_driver_checks.h"

namespace lauv::test {

std::string as_string(const std::vector<std::uint8_t>& b);

// A LUCL frame from a byte stream: sync, SIZE 1..127, CMD, payload, checksum.
struct LuclFrame {
  std::uint8_t cmd = 0;
  std::string payload;
  std::size_t length = 0;
  double first_byte_s = 0, last_byte_s = 0;
};


// Splits `stream` (bytes with per-byte stamps) into frames; problem says why it stopped.
std::vector<LuclFrame> lucl_frames(const StampedStream& s, std::string& problem);

// One request/reply exchange with a LUCL device: the reply must be exactly one frame.
LuclFrame lucl_exchange(int fd, const std::vector<std::uint8_t>& request, std::size_t reply_bytes, TimingStats& stats,
                        const std::string& what, double timeout_s = kReplyTimeout_s);

}  // namespace lauv::test
