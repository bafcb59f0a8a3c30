// A copy of DUNE's Keller reply handling as keller.md describes it, to check the twin's
// replies the way the on-board driver will: echo first (when on), then ADDR FUNC, exactly
// the data bytes that function takes, CRC_H CRC_L.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "keller_ahrs_harness.h"
#include "keller_crc.h"

namespace lauv::test {

inline std::size_t dune_keller_data_bytes(std::uint8_t function) {
  if ((function & 0x80u) != 0) return 1;  // exception code
  switch (function) {
    case 48: return 6;
    case 69: return 4;
    case 73: return 5;
    case 95: return 1;
    default: return 6;
  }
}

struct DuneKellerReply {
  std::uint8_t function = 0;
  Bytes data;
  std::size_t length = 0;  // bytes consumed
  bool crc_ok = false;
};

// Parses one reply at the start of `bytes`; nullopt when it never completes (a timeout).
inline std::optional<DuneKellerReply> dune_parse_keller_reply(const Bytes& bytes, std::size_t from = 0,
                                                              std::uint8_t address = 250) {
  if (bytes.size() < from + 2 || bytes[from] != address) return std::nullopt;
  DuneKellerReply r;
  r.function = bytes[from + 1];
  const std::size_t data_n = dune_keller_data_bytes(r.function);
  r.length = 2 + data_n + 2;
  if (bytes.size() < from + r.length) return std::nullopt;
  r.data.assign(bytes.begin() + static_cast<std::ptrdiff_t>(from + 2),
                bytes.begin() + static_cast<std::ptrdiff_t>(from + 2 + data_n));
  r.crc_ok = shim::keller_crc_ok(bytes.data() + from, r.length);
  return r;
}

// The echo check, then exactly one well-formed reply and nothing else.
inline ::testing::AssertionResult dune_accepts(const Bytes& wire, const Bytes& request, bool echo = true,
                                               std::uint8_t address = 250) {
  std::size_t at = 0;
  if (echo) {
    if (wire.size() < request.size() || !std::equal(request.begin(), request.end(), wire.begin()))
      return ::testing::AssertionFailure() << "echo mismatch: " << hex_of(wire);
    at = request.size();
  }
  const auto reply = dune_parse_keller_reply(wire, at, address);
  if (!reply) return ::testing::AssertionFailure() << "reply never completes: " << hex_of(wire);
  if (!reply->crc_ok) return ::testing::AssertionFailure() << "CRC error: " << hex_of(wire);
  if (at + reply->length != wire.size())
    return ::testing::AssertionFailure() << "extra bytes after the reply: " << hex_of(wire);
  return ::testing::AssertionSuccess();
}

inline float be_float(const Bytes& b, std::size_t at) {
  const std::uint32_t bits = (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
                             (std::uint32_t{b[at + 2]} << 8) | b[at + 3];
  return std::bit_cast<float>(bits);
}

// DUNE's conversion: metres from bar, in float32.
inline float dune_depth_m(float p1_bar) { return p1_bar * 100000.0f / (9.80665f * 1025.0f); }

}  // namespace lauv::test
