// Every request DUNE wrote in captures/keller.txt gets the right reply: the echo, then the
// frame keller.md specifies for that request and the world the test sets up.
#include <gtest/gtest.h>

#include "keller_ahrs_harness.h"
#include "keller_dune_parser.h"
#include "keller_twin.h"

namespace lauv::test {
namespace {

const Bytes kF48 = hex("FA 30 04 43");
const Bytes kF69 = hex("FA 45 E3 82");
const Bytes kF73P1 = hex("FA 49 01 A1 A7");
const Bytes kF73Tob1 = hex("FA 49 04 A2 67");
const Bytes kF95Zero = hex("FA 5F 00 01 68");

// The capture's stand-in device happened to model this world: surface, water at 15 degC.
SerialWorld capture_world() {
  SerialWorld w;
  w.environment.surface_temperature_degC = 15.0;
  w.environment.temperature_gradient_degC_per_m = 0.0;
  return w;
}

std::vector<CaptureLine> requests_in(const std::vector<CaptureLine>& lines, char section) {
  std::vector<CaptureLine> out;
  for (const auto& l : lines)
    if (l.section == section && l.from_driver) out.push_back(l);
  return out;
}

// The line the stand-in device sent right after `request` (when there is one).
const CaptureLine* stand_in_reply(const std::vector<CaptureLine>& lines, const CaptureLine& request) {
  for (std::size_t i = 0; i + 1 < lines.size(); ++i)
    if (lines[i].from_driver && lines[i].t_rel_s == request.t_rel_s && lines[i].bytes == request.bytes)
      return lines[i + 1].from_driver ? nullptr : &lines[i + 1];
  return nullptr;
}

TEST(KellerCapture, SectionAEveryActivationF48IsAnswered) {
  const auto lines = load_capture("keller");
  const auto a = requests_in(lines, 'A');
  ASSERT_EQ(a.size(), 7u);
  SerialWorld world = capture_world();
  RecordingSink sink;
  shim::KellerTwin twin({}, {}, world.environment, 1, &sink);
  twin.set_output(&sink);
  bool first = true;
  for (const auto& r : a) {
    ASSERT_EQ(r.bytes, kF48);
    EXPECT_EQ(exchange(twin, world, sink, r.bytes, r.t_rel_s), concat({kF48, shim::keller_f48_reply(250, !first)})) << r.t_rel_s;
    first = false;
  }
}

TEST(KellerCapture, SectionsBAndCEveryRequestGetsTheSpecifiedReply) {
  const auto lines = load_capture("keller");
  const auto b = requests_in(lines, 'B'), c = requests_in(lines, 'C');
  ASSERT_GE(b.size(), 20u);
  ASSERT_GE(c.size(), 20u);
  SerialWorld world = capture_world();
  RecordingSink sink;
  shim::KellerTwin twin({}, {}, world.environment, 1, &sink);  // noise-free cell
  bool initialised = false, zeroed = false;
  std::size_t same_as_stand_in = 0, compared = 0;
  const auto expected_reply = [&](const Bytes& request, double depth_m) -> Bytes {
    if (request == kF48) return shim::keller_f48_reply(250, initialised);
    if (request == kF69) return shim::keller_f69_reply(250, 123456);
    if (request == kF95Zero) return shim::keller_f95_reply(250);
    if (request == kF73Tob1) return shim::keller_f73_reply(250, 15.0f);
    EXPECT_EQ(request, kF73P1);
    const double gauge_bar = depth_m * 1025.0 * 9.80665 / 1e5;
    return shim::keller_f73_reply(250, static_cast<float>(zeroed ? gauge_bar : 1.01325 + gauge_bar));
  };
  for (const char section : {'B', 'C'}) {
    // Start-up at the surface; the plan runs at 2 m.
    const double depth_m = section == 'B' ? 0.0 : 2.0;
    world.truth.position_ned_m.z() = depth_m;
    for (const auto& r : section == 'B' ? b : c) {
      const Bytes wire = exchange(twin, world, sink, r.bytes, r.t_rel_s, 0.02);
      const Bytes want = concat({r.bytes, expected_reply(r.bytes, depth_m)});
      EXPECT_EQ(wire, want) << section << " " << r.t_rel_s << ": " << hex_of(r.bytes);
      EXPECT_TRUE(dune_accepts(wire, r.bytes));
      // The stand-in is not authoritative, but where the spec agrees the bytes are the same.
      if (const CaptureLine* theirs = stand_in_reply(lines, r); theirs && section == 'B') {
        ++compared;
        same_as_stand_in += theirs->bytes == wire ? 1 : 0;
      }
      if (r.bytes == kF48) initialised = true;
      if (r.bytes == kF95Zero) zeroed = true;
    }
  }
  EXPECT_TRUE(zeroed);
  EXPECT_EQ(compared, b.size());
  EXPECT_EQ(same_as_stand_in, compared);  // section B: surface, 15 degC, zeroed by F95
  EXPECT_EQ(twin.counters().bad_requests, 0u);
  EXPECT_EQ(twin.counters().requests, b.size() + c.size());
}

TEST(KellerCapture, TenHzCycleKeepsUpAtTheCaptureTiming) {
  // Section C's timing: two exchanges per 0.1 s; each reply starts within 50 ms of its request.
  const auto lines = load_capture("keller");
  SerialWorld world = capture_world();
  RecordingSink sink;
  shim::KellerTwin twin({}, {}, world.environment, 1, &sink);
  twin.set_output(&sink);
  exchange(twin, world, sink, kF48, 59.0);
  exchange(twin, world, sink, kF69, 59.1);
  for (const auto& r : requests_in(lines, 'C')) {
    const auto writes = exchange_writes(twin, world, sink, r.bytes, r.t_rel_s, 0.02);
    ASSERT_EQ(writes.size(), 2u);
    EXPECT_DOUBLE_EQ(writes[0].t_s, r.t_rel_s);  // echo at once
    EXPECT_LE(writes[1].t_s - r.t_rel_s, 0.05);
    EXPECT_EQ(writes[1].bytes.size(), 9u);
  }
}

}  // namespace
}  // namespace lauv::test
