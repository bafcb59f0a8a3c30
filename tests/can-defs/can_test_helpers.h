// Small helpers for the can-defs tests: frames as hex strings, hand-made signals.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "dbc.h"

namespace lauv::can::test {

inline std::string hex(const std::array<std::uint8_t, 8>& bytes, std::size_t n = 8) {
  static const char* digits = "0123456789ABCDEF";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += digits[bytes[i] >> 4];
    s += digits[bytes[i] & 0x0F];
  }
  return s;
}

inline SignalDef make_signal(std::uint32_t start_bit, std::uint32_t length, ByteOrder order, bool is_signed,
                             double factor = 1.0, double offset = 0.0) {
  SignalDef s;
  s.name = "S";
  s.start_bit = start_bit;
  s.length = length;
  s.byte_order = order;
  s.is_signed = is_signed;
  s.factor = factor;
  s.offset = offset;
  return s;
}

}  // namespace lauv::can::test
