// What several fault kinds share: how a fault's bits are flipped, how a sampled field is
// offset, how traffic is put on a link at a rate, and the values only traffic kinds read.
#pragma once

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "angle_units.h"
#include "candump.h"
#include "config/config_error.h"
#include "config/param_schema.h"
#include "faults/fault_engine.h"

namespace lauv::bridge::kinds {

// Flips `bits` random bits of a chunk.
inline void flip_bits(sim::Random& random, std::vector<std::uint8_t>& bytes, int bits) {
  if (bytes.empty()) return;
  for (int i = 0; i < bits; ++i) {
    const auto bit = static_cast<std::size_t>(random.uniform() * static_cast<double>(8 * bytes.size()));
    bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
}

// Adds delta (in the field's unit: m, m/s, deg, deg/s) to one field (Condition::variables())
// of the state.
inline void offset_field(sim::VehicleState& s, int variable, double delta) {
  using sim::kRadPerDeg;
  switch (variable) {
    case 1: s.position_ned_m.z() += delta; break;
    case 2: s.position_ned_m.x() += delta; break;
    case 3: s.position_ned_m.y() += delta; break;
    case 4: s.euler.phi_rad += delta * kRadPerDeg; break;
    case 5: s.euler.theta_rad += delta * kRadPerDeg; break;
    case 6: s.euler.psi_rad += delta * kRadPerDeg; break;
    case 7: s.nu(0) += delta; break;
    case 8: s.nu(1) += delta; break;
    case 9: s.nu(2) += delta; break;
    case 10: s.nu(3) += delta * kRadPerDeg; break;
    case 11: s.nu(4) += delta * kRadPerDeg; break;
    case 12: s.nu(5) += delta * kRadPerDeg; break;
    default: break;
  }
}

// The times of a fault's k-th injection at rate_hz since its activation, in [t0_s, t1_s):
// from the count, not a running sum (no drift, exactly rate_hz a second), none at or after
// the end of the fault's window. make(t) is called for each.
template <typename Make>
void at_rate(FaultEntry& e, double rate_hz, std::uint64_t& emitted, double t0_s, double t1_s, Make&& make) {
  const double end_s = e.spec.duration_s ? std::min(t1_s, e.on_s + *e.spec.duration_s) : t1_s;
  for (double t = e.on_s + static_cast<double>(emitted) / rate_hz; t < end_s - 1e-9;
       t = e.on_s + static_cast<double>(++emitted) / rate_hz)
    make(std::max(t, t0_s));
}

// params.frame: a CAN frame in candump syntax (ID#DATA), kept as written for messages.
inline void read_candump_frame(const YAML::Node& n, const std::string& file, const std::string& path, std::string& text,
                               can::CanFrame& frame) {
  if (!n.IsScalar()) throw ConfigError(file, line_of(n), path, "expected a string");
  text = n.Scalar();
  // ID#DATA with an ID of 1 to 8 hex digits (more than 3: extended), data without separators, no remote frame.
  constexpr can::CandumpFrameSyntax kFaultFrame{.any_id_width = true, .remote = false, .byte_dots = false};
  std::string why;
  const can::CandumpFrameKind parsed = can::parse_candump_frame(text, frame, why, kFaultFrame);
  if (parsed == can::CandumpFrameKind::kMalformed)
    throw ConfigError(file, line_of(n), path,
                      fmt::format("'{}' is not a CAN frame in candump syntax (e.g. 010#0102030405060708)", text));
  if (parsed != can::CandumpFrameKind::kFrame)  // an error frame's flag is beyond 29 bits too
    throw ConfigError(file, line_of(n), path,
                      fmt::format("'{}': the ID does not fit in {} bits", text, frame.extended ? 29 : 11));
}

// params.bytes: hex bytes, spaces and colons ignored ("FA 30 04 43").
inline std::vector<std::uint8_t> read_hex_bytes(const YAML::Node& n, const std::string& file, const std::string& path) {
  if (!n.IsScalar()) throw ConfigError(file, line_of(n), path, "expected a string");
  std::string digits;
  for (char ch : n.Scalar())
    if (ch != ' ' && ch != ':') digits += ch;
  const auto bad = [&] { return ConfigError(file, line_of(n), path, "expected hex bytes, e.g. \"FA 30 04 43\""); };
  if (digits.empty() || digits.size() % 2 != 0) throw bad();
  std::vector<std::uint8_t> out;
  for (size_t i = 0; i < digits.size(); i += 2) {
    unsigned v = 0;
    const auto r = std::from_chars(digits.data() + i, digits.data() + i + 2, v, 16);
    if (r.ec != std::errc() || r.ptr != digits.data() + i + 2) throw bad();
    out.push_back(static_cast<std::uint8_t>(v));
  }
  return out;
}

}  // namespace lauv::bridge::kinds
