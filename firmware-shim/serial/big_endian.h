#pragma once
// Big-endian (network order) fields of the serial devices' binary frames (Keller, 3DM-GX3, BROOM).

#include <bit>
#include <cstdint>
#include <vector>

namespace lauv::shim {

inline void put_be16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 8u));
  out.push_back(static_cast<std::uint8_t>(v & 0xFFu));
}

inline void put_be32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>((v >> shift) & 0xFFu));
}

inline void put_be_float(std::vector<std::uint8_t>& out, float v) { put_be32(out, std::bit_cast<std::uint32_t>(v)); }

inline std::uint16_t get_be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }

inline std::uint32_t get_be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

inline float get_be_float(const std::uint8_t* p) { return std::bit_cast<float>(get_be32(p)); }

}  // namespace lauv::shim
