// The LUCL twins (BROOM, SCRTv4) on the serial bench (serial_bench.h): the world they are
// tested in and an independent strict check of the device's byte stream.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "actuator_dynamics.h"
#include "serial_bench.h"
#include "vehicle_fixture.h"

namespace lauv::test::lucl_test {

// A vehicle at 5 m depth, at rest, four fins centred, in the default environment.
inline SerialWorld lucl_world() { return SerialWorld(sim::Vector3(0, 0, 5), sim::EnvironmentParams{}); }

// One complete frame as a strict host would read it.
struct CheckedFrame {
  std::uint8_t cmd;
  Bytes payload;
  Bytes raw;
};

// Independent of the twin's encoder: every byte must belong to a well-formed frame
// (sync, SIZE 1..127, correct checksum), and the stream must end on a frame boundary.
inline std::vector<CheckedFrame> strict_frames(const Bytes& s, std::string* problem = nullptr) {
  std::vector<CheckedFrame> out;
  std::size_t i = 0;
  const auto fail = [&](const std::string& why) {
    if (problem != nullptr) *problem = fmt::format("at byte {}: {}", i, why);
    return out;
  };
  while (i < s.size()) {
    if (s[i] != 0x2A) return fail(fmt::format("{:02X} outside a frame", s[i]));
    if (i + 1 >= s.size()) return fail("frame cut after the sync byte");
    const std::size_t size = s[i + 1];
    if (size == 0 || size > 127) return fail(fmt::format("SIZE {}", size));
    const std::size_t total = size + 3;
    if (i + total > s.size()) return fail("frame cut short");
    std::uint8_t x = 0;
    for (std::size_t k = i; k < i + total - 1; ++k) x = static_cast<std::uint8_t>(x ^ s[k]);
    if ((x | 0x80) != s[i + total - 1]) return fail("bad checksum");
    out.push_back({s[i + 2], Bytes(s.begin() + static_cast<long>(i) + 3, s.begin() + static_cast<long>(i + total) - 1),
                   Bytes(s.begin() + static_cast<long>(i), s.begin() + static_cast<long>(i + total))});
    i += total;
  }
  if (problem != nullptr) problem->clear();
  return out;
}

// The shipped vehicle's servo and motor dynamics, as the bridge's physics would run them.
inline auto lauv_actuator_physics() {
  return [dynamics = sim::ActuatorDynamics(lauv_4fin().vehicle)](SerialWorld& w, double dt_s) {
    dynamics.advance(w.setpoints, dt_s, w.actuators);
  };
}

}  // namespace lauv::test::lucl_test
