// BROOM motor controller twin: every test vector of broom.md, the driver's requests of the
// captures (sections A-C), the ACTUATE <-> physics mapping, STATE, watchdog and errors.
#include <gtest/gtest.h>

#include <cmath>

#include "broom_twin.h"
#include "lucl_test_harness.h"

namespace lauv::test::lucl_test {
namespace {

struct Broom {
  explicit Broom(shim::BroomParams p = {}, double t0_s = 1.0) : params(p), twin(params, &events), bench(twin, lucl_world(), t0_s) {}
  shim::BroomParams params;
  RecordingSink events;
  shim::BroomTwin twin;
  Bench bench;
  // The only frame a request got back.
  Bytes reply_to(const Bytes& request) {
    const Bytes out = bench.exchange(request);
    std::string problem;
    const auto frames = strict_frames(out, &problem);
    EXPECT_EQ(problem, "");
    EXPECT_EQ(frames.size(), 1u) << hex_of(out);
    return out;
  }
};

// The motor model of the twin's defaults, written out independently (broom.md's
// suggestions: 12.0 V and 1.5 A at 1250 rpm, electrical speed / 10 in the device's sign).
Bytes expected_actuate_reply(double shaft_rpm) {
  const double v = 0.0096 * std::abs(shaft_rpm), a = 9.6e-7 * shaft_rpm * shaft_rpm;
  const auto be16 = [](long x) {
    const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(x));
    return Bytes{static_cast<std::uint8_t>(u >> 8), static_cast<std::uint8_t>(u & 0xFF)};
  };
  const Bytes payload = concat({be16(std::lround(v / 0.125)), be16(std::lround(a * 32)), be16(std::lround(-shaft_rpm * 12 / 10))});
  return shim::lucl::encode_frame(0x02, payload);
}

// What DUNE's driver does with an ACTUATE reply's speed: RPM = s * raw * 10 / pole_pairs,
// integer arithmetic truncating towards zero, s = -1 for Inverted Rotation.
int dune_rpm_from_reply(const Bytes& frame) {
  const auto raw = static_cast<std::int16_t>((frame[7] << 8) | frame[8]);
  return -1 * raw * 10 / 12;
}

// ---- broom.md test vectors -------------------------------------------------------------

TEST(BroomVectors, V1V2_BaudProbeIsAnsweredWithLostSync) {
  Broom b;
  const Bytes ten = b.bench.exchange(Bytes(10, 0x00));
  Bytes expected;
  for (int i = 0; i < 10; ++i) expected = concat({expected, hex("2A 01 E1 CA")});
  EXPECT_EQ(ten, expected);
  b.bench.run(0.1);
  const std::size_t mark = b.bench.sink.writes.size();
  const double t = b.bench.now();
  EXPECT_EQ(b.bench.exchange(hex("00")), hex("2A 01 E1 CA"));
  // DUNE reads one byte within 100 ms: the sync byte, well inside the spec's 50 ms.
  EXPECT_LT(b.bench.sink.writes[mark].t_s - t, 0.050);
  EXPECT_EQ(b.bench.sink.writes[mark].bytes[0], 0x2A);
}

TEST(BroomVectors, V3_Version120) { EXPECT_EQ(Broom().reply_to(hex("2A 01 00 AB")), hex("2A 04 00 01 02 00 AD")); }

TEST(BroomVectors, V4V5_GeneralConfigUpToDate) {
  EXPECT_EQ(Broom().reply_to(hex("2A 01 03 A8")), hex("2A 07 03 00 1E 55 4B 64 32 F8"));
}

TEST(BroomVectors, V5b_StaleGeneralConfigIsRewrittenAndEchoed) {
  Broom b;
  b.twin.set_config_area(0x03, {0, 10, 80, 70, 90, 40});
  EXPECT_EQ(b.reply_to(hex("2A 01 03 A8")), hex("2A 07 03 00 0A 50 46 5A 28 C0"));
  EXPECT_EQ(b.reply_to(hex("2A 07 03 00 1E 55 4B 64 32 F8")), hex("2A 07 03 00 1E 55 4B 64 32 F8"));
  EXPECT_EQ(b.reply_to(hex("2A 01 03 A8")), hex("2A 07 03 00 1E 55 4B 64 32 F8"));
  EXPECT_TRUE(b.events.has_event("config_written"));
}

TEST(BroomVectors, V6V7V8_TableConfigs) {
  Broom b;
  EXPECT_EQ(b.reply_to(hex("2A 01 04 AF")), hex("2A 0A 04 FF 01 01 00 00 00 00 00 00 DB"));
  EXPECT_EQ(b.reply_to(hex("2A 01 05 AE")), hex("2A 0A 05 AD 00 02 52 00 F0 FE 9E FD B5"));
  EXPECT_EQ(b.reply_to(hex("2A 01 06 AD")), hex("2A 0A 06 60 09 0A 83 FE 49 01 B5 FE BB"));
}

TEST(BroomVectors, TableConfigsAreRewrittenAndEchoed) {
  Broom b;
  for (std::uint8_t cmd = 0x04; cmd <= 0x06; ++cmd) {
    const Bytes zeros(9, 0x00);
    EXPECT_EQ(b.reply_to(shim::lucl::encode_frame(cmd, zeros)), shim::lucl::encode_frame(cmd, zeros));
    EXPECT_EQ(b.twin.config_area(cmd), zeros);
  }
}

TEST(BroomVectors, V9V10_IdleActuateAllZero) {
  Broom b;
  EXPECT_EQ(b.reply_to(hex("2A 03 02 00 00 AB")), hex("2A 07 02 00 00 00 00 00 00 AF"));
  EXPECT_EQ(b.bench.world.setpoints.propeller_rpm, 0.0);
}

TEST(BroomVectors, V11V14_HalfThrustIs1250RpmAndTheReplyAtThatSpeed) {
  Broom b;
  b.bench.world.actuators.propeller_rpm = 1250.0;  // the motor has settled
  const Bytes reply = b.reply_to(hex("2A 03 02 C3 6A 82"));
  EXPECT_EQ(reply, hex("2A 07 02 00 60 00 30 FA 24 A1"));
  EXPECT_DOUBLE_EQ(b.bench.world.setpoints.propeller_rpm, 1250.0);
  EXPECT_DOUBLE_EQ(b.twin.shaft_rpm_setpoint(), 1250.0);
  EXPECT_EQ(dune_rpm_from_reply(reply), 1250);
}

TEST(BroomVectors, V12_QuarterAstern) {
  Broom b;
  b.reply_to(hex("2A 03 02 C0 4B A0"));
  EXPECT_DOUBLE_EQ(b.bench.world.setpoints.propeller_rpm, -625.0);
}

TEST(BroomVectors, V13_FullAhead) {
  Broom b;
  b.reply_to(hex("2A 03 02 C2 D4 BD"));
  EXPECT_DOUBLE_EQ(b.bench.world.setpoints.propeller_rpm, 2500.0);
}

TEST(BroomVectors, V15V16_StateNoErrors) {
  // 25 degC water; the controller draws 1.0 A with the motor at rest and its bridge
  // does not warm with it: 35/30/25 degC, 3.300 V, 29.50 V (29.45 under load), 0.998 A.
  shim::BroomParams p;
  p.bridge_idle_current_A = 1.0;
  p.bridge_heating_degC_per_A = 0.0;
  Broom b(p);
  b.bench.world.set_water_temperature(25.0);
  b.bench.step();
  EXPECT_EQ(b.reply_to(hex("2A 02 01 00 A9")), hex("2A 09 01 00 23 1E 19 84 76 00 33 C7"));
}

TEST(BroomVectors, V17V18_PowerErrorLatchedAndAcknowledged) {
  shim::BroomParams p;
  p.supply_voltage_V = 20.0;  // below power_good_min_V: power not good, bridge off
  Broom b(p);
  b.bench.world.set_water_temperature(25.0);
  b.bench.step();
  EXPECT_EQ(b.reply_to(hex("2A 02 01 00 A9")), hex("2A 09 01 04 23 1E 19 84 50 00 00 D6"));
  // DUNE acknowledges 0x04; the battery is still low, so the bit comes straight back.
  EXPECT_EQ(b.reply_to(hex("2A 02 01 04 AD")), hex("2A 09 01 04 23 1E 19 84 50 00 00 D6"));
  // The bridge is off: the motor does not run whatever DUNE asks.
  b.reply_to(hex("2A 03 02 C3 6A 82"));
  b.bench.step();
  EXPECT_EQ(b.bench.world.setpoints.propeller_rpm, 0.0);
}

TEST(BroomVectors, V19_ResetRebootsWithoutAReplyAndKeepsTheEeprom) {
  Broom b;
  b.reply_to(hex("2A 07 03 00 0A 50 46 5A 28 C0"));
  b.bench.world.actuators.propeller_rpm = 1250.0;
  b.reply_to(hex("2A 03 02 C3 6A 82"));
  EXPECT_TRUE(b.bench.exchange(hex("2A 01 FF D4")).empty());
  EXPECT_EQ(b.bench.world.setpoints.propeller_rpm, 0.0);
  EXPECT_TRUE(b.events.has_event("reset"));
  EXPECT_TRUE(b.bench.exchange(hex("2A 01 00 AB")).empty()) << "deaf while booting";
  b.bench.run(b.params.boot_time_s);
  EXPECT_EQ(b.reply_to(hex("2A 01 00 AB")), hex("2A 04 00 01 02 00 AD"));
  EXPECT_EQ(b.reply_to(hex("2A 01 03 A8")), hex("2A 07 03 00 0A 50 46 5A 28 C0"));
  b.bench.step();
  EXPECT_EQ(b.bench.world.setpoints.propeller_rpm, 0.0) << "no set-point survives a reboot";
}

// ---- Errors -----------------------------------------------------------------------------

TEST(BroomErrors, UnknownCommandWrongLengthsAndBadChecksum) {
  Broom b;
  EXPECT_EQ(b.reply_to(shim::lucl::encode_frame(0x07)), hex("2A 01 E0 CB"));
  EXPECT_EQ(b.reply_to(shim::lucl::encode_frame(0x02, Bytes{0xC3})), hex("2A 01 E7 CC"));
  EXPECT_EQ(b.reply_to(shim::lucl::encode_frame(0x01, Bytes{})), hex("2A 01 E7 CC"));
  EXPECT_EQ(b.reply_to(shim::lucl::encode_frame(0x03, Bytes{1, 2, 3})), hex("2A 01 E7 CC"));
  EXPECT_EQ(b.reply_to(shim::lucl::encode_frame(0x05, Bytes(6, 0))), hex("2A 01 E7 CC"));
  EXPECT_EQ(b.reply_to(hex("2A 03 02 C3 6A 83")), hex("2A 01 E5 CE"));
  EXPECT_EQ(b.twin.counters().bad_requests, 6u);
  EXPECT_EQ(b.twin.config_area(0x05), hex("AD 00 02 52 00 F0 FE 9E FD")) << "rejected writes change nothing";
  EXPECT_EQ(b.bench.world.setpoints.propeller_rpm, 0.0) << "a corrupted ACTUATE moves nothing";
}

TEST(BroomErrors, OverTemperatureStopsTheMotorAndStaysLatchedUntilAcknowledged) {
  shim::BroomParams p;
  p.thermal_time_constant_s = 1.0;
  p.motor_heating_degC_per_A = 40.0;  // 2.16 A at 1500 rpm: 104 degC, far above the 85 degC limit
  Broom b(p);
  b.bench.world.actuators.propeller_rpm = 1500.0;  // a motor that ran hot
  b.reply_to(shim::lucl::encode_frame(0x02, Bytes{0xC3, 0x4C}));  // a = -180: 1500 rpm
  EXPECT_DOUBLE_EQ(b.twin.shaft_rpm_setpoint(), 1500.0);
  EXPECT_EQ(b.twin.error_bits() & shim::BroomTwin::kErrorMotorTemp, shim::BroomTwin::kErrorMotorTemp);
  EXPECT_EQ(b.bench.world.setpoints.propeller_rpm, 0.0) << "bridge off";
  b.bench.world.actuators.propeller_rpm = 0.0;  // the motor stopped; it cools towards the water
  b.bench.run(0.3);                             // 81.8 degC: still above the 75 degC release
  EXPECT_EQ(b.bench.world.setpoints.propeller_rpm, 0.0);
  b.bench.run(0.2);  // 70.2 degC
  EXPECT_DOUBLE_EQ(b.bench.world.setpoints.propeller_rpm, 1500.0) << "the bridge is back on";
  EXPECT_EQ(b.reply_to(hex("2A 02 01 00 A9"))[3], 0x80) << "latched until acknowledged";
  EXPECT_EQ(b.reply_to(shim::lucl::encode_frame(0x01, Bytes{0x80}))[3], 0x00);
}

// ---- Physics mapping ------------------------------------------------------------------

TEST(BroomPhysics, SpeedReplyFollowsTheMotorModel) {
  Broom b;
  auto physics = lauv_actuator_physics();
  double max_error_rpm = 0.0;
  for (int tick = 0; tick < 40; ++tick) {  // 4 s of DUNE's 10 Hz ACTUATE at u = +0.5
    const double actual = b.bench.world.actuators.propeller_rpm;
    const Bytes reply = b.reply_to(hex("2A 03 02 C3 6A 82"));
    EXPECT_EQ(reply, expected_actuate_reply(actual)) << "tick " << tick;
    max_error_rpm = std::max(max_error_rpm, std::abs(dune_rpm_from_reply(reply) - actual));
    b.bench.run_with_physics(0.09, physics);
  }
  EXPECT_LT(max_error_rpm, 1.5);
  // After 4 s (13 time constants) the motor has settled: vector 14 exactly.
  EXPECT_NEAR(b.bench.world.actuators.propeller_rpm, 1250.0, 0.01);
  EXPECT_EQ(b.reply_to(hex("2A 03 02 C3 6A 82")), hex("2A 07 02 00 60 00 30 FA 24 A1"));
}

TEST(BroomPhysics, OtherModesAndRotationSense) {
  {
    Broom b;
    b.reply_to(shim::lucl::encode_frame(0x02, Bytes{0x40, 0xFF}));  // duty +255/511
    EXPECT_NEAR(b.bench.world.setpoints.propeller_rpm, -255.0 / 511.0 * 29.5 / 0.0096, 1e-6);
    b.reply_to(shim::lucl::encode_frame(0x02, Bytes{0x80, 0x02}));  // +2 A
    EXPECT_NEAR(b.bench.world.setpoints.propeller_rpm, -std::sqrt(2.0 / 9.6e-7), 1e-6);
    b.reply_to(shim::lucl::encode_frame(0x02, Bytes{0x03, 0x6A}));  // mode none: motor off
    EXPECT_EQ(b.bench.world.setpoints.propeller_rpm, 0.0);
  }
  {
    shim::BroomParams p;
    p.inverted_rotation = false;
    Broom b(p);
    b.bench.world.actuators.propeller_rpm = -1250.0;
    const Bytes reply = b.reply_to(hex("2A 03 02 C3 6A 82"));
    EXPECT_DOUBLE_EQ(b.bench.world.setpoints.propeller_rpm, -1250.0);
    EXPECT_EQ(reply, hex("2A 07 02 00 60 00 30 FA 24 A1")) << "device sense: still -1500";
  }
}

TEST(BroomPhysics, StateTemperaturesAndCurrentsRiseWithTheLoad) {
  shim::BroomParams p;
  Broom b(p);
  b.bench.world.set_water_temperature(15.0);
  b.bench.world.actuators.propeller_rpm = 2000.0;
  b.reply_to(shim::lucl::encode_frame(0x02, Bytes{0xC3, 0x10}));  // a = -240: 2000 rpm
  b.bench.step();
  const Bytes state = b.reply_to(hex("2A 02 01 00 A9"));
  const double motor_A = 9.6e-7 * 2000 * 2000;              // 3.84 A
  const double bridge_A = 0.05 + 0.0096 * 2000 * motor_A / 29.5;  // power balance
  EXPECT_EQ(state[3], 0x00);
  EXPECT_EQ(static_cast<std::int8_t>(state[4]), 25);                                  // MCU
  EXPECT_EQ(static_cast<std::int8_t>(state[5]), std::lround(15 + 5 + 2 * bridge_A));  // bridge
  EXPECT_EQ(static_cast<std::int8_t>(state[6]), std::lround(15 + 4 * motor_A));       // motor
  EXPECT_EQ(state[8], std::lround((29.5 - 0.05 * bridge_A) / 0.25));
  EXPECT_EQ(static_cast<std::int16_t>((state[9] << 8) | state[10]), std::lround(bridge_A * 51.1));
}

// ---- Watchdog ---------------------------------------------------------------------------

TEST(BroomWatchdog, StopsTheMotorThreeSecondsAfterTheLastActuate) {
  Broom b;
  for (int tick = 0; tick < 10; ++tick) {
    b.reply_to(hex("2A 03 02 C3 6A 82"));
    b.bench.run(0.09);
  }
  const double t_last = b.bench.now() - 0.1;
  b.bench.run_until(t_last + 2.9);
  EXPECT_DOUBLE_EQ(b.bench.world.setpoints.propeller_rpm, 1250.0);
  EXPECT_FALSE(b.twin.watchdog_tripped());
  b.bench.run_until(t_last + 3.1);
  EXPECT_EQ(b.bench.world.setpoints.propeller_rpm, 0.0);
  EXPECT_TRUE(b.twin.watchdog_tripped());
  EXPECT_TRUE(b.events.has_event("watchdog"));
  // The next ACTUATE (DUNE after its restart) drives the motor again.
  b.reply_to(hex("2A 03 02 C3 6A 82"));
  EXPECT_DOUBLE_EQ(b.bench.world.setpoints.propeller_rpm, 1250.0);
}

TEST(BroomWatchdog, TimeoutComesFromTheEeprom) {
  Broom b;
  b.reply_to(shim::lucl::encode_frame(0x03, Bytes{0, 10, 85, 75, 100, 50}));  // 1.0 s
  b.reply_to(hex("2A 03 02 C3 6A 82"));
  b.bench.run(0.9);
  EXPECT_FALSE(b.twin.watchdog_tripped());
  b.bench.run(0.2);
  EXPECT_TRUE(b.twin.watchdog_tripped());

  Broom off;
  off.reply_to(shim::lucl::encode_frame(0x03, Bytes{0, 0, 85, 75, 100, 50}));  // 0: disabled
  off.reply_to(hex("2A 03 02 C3 6A 82"));
  off.bench.run(20.0);
  EXPECT_DOUBLE_EQ(off.bench.world.setpoints.propeller_rpm, 1250.0);
}

// ---- Captures: every request the unmodified driver wrote --------------------------------

struct Exchange {
  CaptureLine request;
  double t_s;
  std::vector<CheckedFrame> replies;
};

// Replays one section's driver lines at their times (with the motor and servo physics
// running) and collects what the twin answered before the driver's next write.
std::vector<Exchange> replay(Broom& b, const std::vector<CaptureLine>& lines, char section,
                             std::vector<double>* actual_rpm_at_request = nullptr) {
  auto physics = lauv_actuator_physics();
  std::vector<CaptureLine> requests;
  for (const auto& l : lines)
    if (l.section == section && l.from_driver) requests.push_back(l);
  std::vector<Exchange> out;
  for (std::size_t i = 0; i < requests.size(); ++i) {
    while (b.bench.now() + b.bench.dt() <= requests[i].t_rel_s + 1e-9) b.bench.run_with_physics(b.bench.dt(), physics);
    if (actual_rpm_at_request != nullptr) actual_rpm_at_request->push_back(b.bench.world.actuators.propeller_rpm);
    const std::size_t mark = b.bench.sink.writes.size();
    const double t = b.bench.now();
    b.bench.send(requests[i].bytes);
    const double t_next = i + 1 < requests.size() ? requests[i + 1].t_rel_s : requests[i].t_rel_s + 0.1;
    do {
      b.bench.run_with_physics(b.bench.dt(), physics);
    } while (b.bench.now() + b.bench.dt() <= t_next + 1e-9);
    std::string problem;
    out.push_back({requests[i], t, strict_frames(b.bench.sink.bytes_since(mark), &problem)});
    EXPECT_EQ(problem, "") << "after " << hex_of(requests[i].bytes);
  }
  return out;
}

bool all_lost_sync(const Exchange& e, std::size_t n) {
  if (e.replies.size() != n) return false;
  for (const auto& f : e.replies)
    if (f.raw != hex("2A 01 E1 CA")) return false;
  return true;
}

TEST(BroomCapture, SectionA_ProbesAndVersionRequests) {
  Broom b({}, 0.0);
  const auto ex = replay(b, load_capture("broom"), 'A');
  ASSERT_EQ(ex.size(), 13u);
  for (const auto& e : ex) {
    if (e.request.bytes[0] == 0x00) {
      EXPECT_TRUE(all_lost_sync(e, e.request.bytes.size())) << e.request.t_rel_s;
    } else {
      ASSERT_EQ(e.replies.size(), 1u);
      EXPECT_EQ(e.replies[0].raw, hex("2A 04 00 01 02 00 AD"));
    }
  }
}

TEST(BroomCapture, SectionB_StartupHandshake) {
  Broom b({}, 0.0);
  const auto ex = replay(b, load_capture("broom"), 'B');
  ASSERT_EQ(ex.size(), 26u);
  int probes = 0, versions = 0, reads = 0, writes = 0, actuates = 0, states = 0;
  for (const auto& e : ex) {
    const Bytes& r = e.request.bytes;
    SCOPED_TRACE(fmt::format("t {:.6f}: {}", e.request.t_rel_s, hex_of(r)));
    if (r[0] == 0x00) {
      EXPECT_TRUE(all_lost_sync(e, r.size()));
      ++probes;
      continue;
    }
    ASSERT_EQ(e.replies.size(), 1u);
    const CheckedFrame& reply = e.replies[0];
    const std::uint8_t cmd = r[2];
    EXPECT_EQ(reply.cmd, cmd) << "matched by code";
    if (cmd == 0x00) {
      EXPECT_EQ(reply.raw, hex("2A 04 00 01 02 00 AD"));
      ++versions;
    } else if (cmd >= 0x03 && cmd <= 0x06 && r[1] == 1) {
      const Bytes expected[] = {hex("2A 07 03 00 1E 55 4B 64 32 F8"), hex("2A 0A 04 FF 01 01 00 00 00 00 00 00 DB"),
                                hex("2A 0A 05 AD 00 02 52 00 F0 FE 9E FD B5"), hex("2A 0A 06 60 09 0A 83 FE 49 01 B5 FE BB")};
      EXPECT_EQ(reply.raw, expected[cmd - 3]) << "DUNE finds its configuration and moves on";
      ++reads;
    } else if (cmd >= 0x03 && cmd <= 0x06) {
      EXPECT_EQ(reply.raw, r) << "a write is echoed";
      ++writes;
    } else if (cmd == 0x02) {
      EXPECT_EQ(reply.payload.size(), 6u);
      EXPECT_EQ(b.twin.shaft_rpm_setpoint(), 0.0);  // c0 00: RPM mode, zero
      ++actuates;
    } else if (cmd == 0x01) {
      ASSERT_EQ(reply.payload.size(), 8u);
      EXPECT_EQ(reply.payload[0], 0x00) << "no error bits";
      ++states;
    }
  }
  EXPECT_EQ(probes, 2);
  EXPECT_EQ(versions, 1);
  EXPECT_EQ(reads, 4);
  EXPECT_EQ(writes, 4);
  EXPECT_EQ(actuates, 14);
  EXPECT_EQ(states, 1);
}

TEST(BroomCapture, SectionC_SteadyThrustAt1000Rpm) {
  Broom b({}, 0.0);
  const auto lines = load_capture("broom");
  replay(b, lines, 'B');
  std::vector<double> actual;
  const auto ex = replay(b, lines, 'C', &actual);
  ASSERT_EQ(ex.size(), 11u);
  for (std::size_t i = 0; i < ex.size(); ++i) {
    const auto& e = ex[i];
    SCOPED_TRACE(fmt::format("t {:.6f}: {}", e.request.t_rel_s, hex_of(e.request.bytes)));
    ASSERT_EQ(e.replies.size(), 1u);
    if (e.request.bytes[2] == 0x02) {
      // c3 88: a = -120, i.e. u = +0.4 -> 1000 rpm; the reply is the motor as it spins up.
      EXPECT_DOUBLE_EQ(b.twin.shaft_rpm_setpoint(), 1000.0);
      EXPECT_EQ(e.replies[0].raw, expected_actuate_reply(actual[i]));
    } else {
      EXPECT_EQ(e.replies[0].cmd, 0x01);
      EXPECT_EQ(e.replies[0].payload.size(), 8u);
    }
  }
  EXPECT_GT(b.bench.world.actuators.propeller_rpm, 900.0);
}

}  // namespace
}  // namespace lauv::test::lucl_test

namespace lauv::test::lucl_test {
namespace {

TEST(BroomTwin, ErrorReplyFaultAnswersEveryFrameWithAnErrorFrame) {
  Broom b;
  ASSERT_TRUE(b.twin.set_error_reply(-1));                                  // E2 "parser error"
  EXPECT_EQ(b.reply_to(hex("2A 01 00 AB")), hex("2A 01 E2 C9"));          // VERSION refused
  ASSERT_TRUE(b.twin.set_error_reply(0xE7));                                // "invalid command arguments"
  EXPECT_EQ(b.reply_to(hex("2A 01 00 AB")), hex("2A 01 E7 CC"));
  EXPECT_FALSE(b.twin.set_error_reply(0x10));                               // not an error code
  ASSERT_TRUE(b.twin.set_error_reply(std::nullopt));
  EXPECT_EQ(b.reply_to(hex("2A 01 00 AB")), hex("2A 04 00 01 02 00 AD"));  // broom.md vector 3 again
}

}  // namespace
}  // namespace lauv::test::lucl_test
