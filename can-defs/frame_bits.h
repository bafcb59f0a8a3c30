// How long a classical CAN frame (ISO 11898-1, CAN 2.0A/B) is on the wire, bit for bit: SOF,
// the arbitration and control fields, the data, the CRC-15 computed over the actual frame,
// the stuff bits its actual bit sequence needs (after five equal bits one of the other value,
// from SOF to the end of the CRC sequence, stuff bits counting in the next run), the CRC
// delimiter, ACK slot and delimiter, EOF and the 3-bit intermission before the next frame may
// start. Standard and extended identifiers, data and remote frames. Pure: no bus, no clock.
#pragma once

#include <cstddef>
#include <cstdint>

#include "can_frame.h"

namespace lauv::can {

struct WireBits {
  int unstuffed_bits = 0;  // SOF .. the last CRC bit, as the fields are
  int stuff_bits = 0;      // what this frame's bit sequence needs
  int total_bits = 0;      // on the bus, up to the end of the intermission
  std::uint16_t crc15 = 0;
};

inline constexpr int kIntermissionBits = 3;
// After the CRC sequence: CRC delimiter, ACK slot, ACK delimiter, 7 bits of EOF, intermission.
inline constexpr int kTrailerBits = 1 + 1 + 1 + 7 + kIntermissionBits;

WireBits wire_bits(const CanFrame& frame);

// An error on the wire (ISO 11898-1 fault confinement), in bits: the frame up to where the
// error is signalled, then the error frame. A bit or stuff error is taken at the first bit of
// the data field (after the DLC for an empty frame), with the stuff bits before it in
// proportion; a CRC error after the ACK delimiter, where every receiver flags it at once.
// The error frame: a 6-bit flag, up to 6 more when the other nodes' flags follow (a bit or
// stuff error: they see the first flag as a stuff violation; a CRC error: all flag together),
// and the 8-bit delimiter; then the intermission.
inline constexpr int kErrorFlagBits = 6, kErrorDelimiterBits = 8;
int bits_before_error(const CanFrame& frame, bool crc_error);
inline int error_frame_bits(bool crc_error) { return kErrorFlagBits + (crc_error ? 0 : kErrorFlagBits) + kErrorDelimiterBits; }

// The frame's time on a bus of bit_rate_bps (SOF to the end of its intermission).
inline double frame_time_s(const CanFrame& frame, double bit_rate_bps) {
  return static_cast<double>(wire_bits(frame).total_bits) / bit_rate_bps;
}

// The arbitration field as it goes on the wire, as a number: of two frames that start
// together the one with the lower key wins (its first differing bit is dominant). Standard:
// ID[10:0], RTR, IDE (0); extended: ID[28:18], SRR (1), IDE (1), ID[17:0], RTR. So a lower ID
// wins, a data frame beats a remote frame of its ID, and a standard frame an extended one of
// the same base ID.
std::uint64_t arbitration_key(const CanFrame& frame);

// CRC-15/CAN (poly 0x4599, init 0, no reflection) over n bits, one bit (0 or 1) per element;
// and over whole bytes, most significant bit first (the catalogue's check: "123456789" -> 0x059E).
std::uint16_t crc15_of_bits(const std::uint8_t* bits, std::size_t n);
std::uint16_t crc15_of_bytes(const std::uint8_t* bytes, std::size_t n);

}  // namespace lauv::can
