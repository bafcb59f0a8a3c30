// A copy of DUNE's 3DM-GX3 reply handling as microstrain-3dm-gx3.md describes it: exactly
// the expected length, the command byte first, the 16-bit sum, big-endian fields; Euler
// angles from the orientation matrix (R = identity).
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <optional>

#include "keller_ahrs_harness.h"
#include "microstrain_3dm_gx3_frames.h"

namespace lauv::test {

inline float gx3_float(const Bytes& b, std::size_t at) {
  const std::uint32_t bits = (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
                             (std::uint32_t{b[at + 2]} << 8) | b[at + 3];
  return std::bit_cast<float>(bits);
}

struct DuneGx3Sample {
  std::array<double, 3> acceleration_m_s2{};
  std::array<double, 3> angular_velocity_rad_s{};
  std::array<double, 3> magnetic_field_G{};
  std::array<double, 9> m{};
  double phi_rad = 0.0, theta_rad = 0.0, psi_rad = 0.0;
  double time_s = 0.0;
};

inline std::optional<DuneGx3Sample> dune_decode_cc(const Bytes& b) {
  if (b.size() != shim::gx3::kCcReplyBytes || b[0] != 0xCC || !shim::gx3_checksum_ok(b.data(), b.size()))
    return std::nullopt;
  DuneGx3Sample s;
  for (std::size_t i = 0; i < 3; ++i) {
    s.acceleration_m_s2[i] = 9.80665 * static_cast<double>(gx3_float(b, 1 + 4 * i));
    s.angular_velocity_rad_s[i] = gx3_float(b, 13 + 4 * i);
    s.magnetic_field_G[i] = gx3_float(b, 25 + 4 * i);
  }
  for (std::size_t i = 0; i < 9; ++i) s.m[i] = gx3_float(b, 37 + 4 * i);
  // M11 M12 M13 / M21 M22 M23 / M31 M32 M33 at indices 0..8.
  s.phi_rad = std::atan2(s.m[5], s.m[8]);
  s.theta_rad = -std::asin(s.m[2]);
  s.psi_rad = std::atan2(s.m[1], s.m[0]);
  const std::uint32_t ticks = (std::uint32_t{b[73]} << 24) | (std::uint32_t{b[74]} << 16) | (std::uint32_t{b[75]} << 8) | b[76];
  s.time_s = ticks / 62500.0;
  return s;
}

// Expected reply length for a command byte (0 = no reply).
inline std::size_t gx3_reply_bytes(std::uint8_t command) {
  switch (command) {
    case shim::gx3::kFirmwareVersion: return shim::gx3::kFirmwareReplyBytes;
    case shim::gx3::kReadEeprom:
    case shim::gx3::kWriteEeprom: return shim::gx3::kEepromReplyBytes;
    case shim::gx3::kAccelRateMagOrientation: return shim::gx3::kCcReplyBytes;
    default: return 0;
  }
}

constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace lauv::test
