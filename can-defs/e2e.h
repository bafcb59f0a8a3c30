// End-to-end protection of the LAUV bus: a 4-bit rolling counter and a CRC-8 per message,
// by the signal names "Counter" and "Crc" (a message without them is unprotected).
// CRC-8H2F (AUTOSAR): polynomial 0x2F, init 0xFF, final XOR 0xFF, not reflected, over the
// 11-bit ID as two bytes big-endian followed by every payload byte except the CRC's byte.
#pragma once

#include <cstddef>
#include <cstdint>

#include "dbc.h"

namespace lauv::can {

std::uint8_t crc8_h2f(const std::uint8_t* bytes, std::size_t n, std::uint8_t crc = 0xFF);  // no final XOR
std::uint8_t frame_crc(const MessageDef& message, const CanFrame& frame);  // what Crc must hold

// Sets Counter (modulo 16) and then Crc, if the message has them.
void seal(const MessageDef& message, CanFrame& frame, std::uint8_t counter);

enum class E2eVerdict {
  kOk,           // fresh and intact
  kWrongLength,  // len differs from the DBC's DLC
  kBadCrc,
  kStale,        // same counter as the previous accepted frame: a repeat
};

// Per-message receive state: checks one frame, and counts lost frames from counter jumps.
class E2eReceiver {
 public:
  E2eVerdict check(const MessageDef& message, const CanFrame& frame);
  std::uint64_t lost_frames() const { return lost_; }
  void reset() { has_last_ = false; }

 private:
  bool has_last_ = false;
  std::uint8_t last_counter_ = 0;
  std::uint64_t lost_ = 0;
};

const char* to_string(E2eVerdict verdict);

}  // namespace lauv::can
