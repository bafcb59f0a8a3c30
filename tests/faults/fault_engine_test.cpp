// The fault engine in virtual time: triggers, lifetimes and each kind's effect on frames,
// bytes, what a device samples and the physics.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "config/config_error.h"
#include "e2e.h"
#include "fault_test_support.h"

namespace lauv::test {
namespace {

using bridge::FaultedFrame;
using bridge::FaultState;

std::vector<FaultedFrame> out_of(FaultBench& b, const can::CanFrame& f, double t) {
  std::vector<FaultedFrame> out;
  b.engine.can_out(f, t, 1e9 + t, out);
  return out;
}

TEST(FaultEngine, TimeTriggerDurationAndRepeat) {
  FaultBench b("repeat");
  const int id = b.add("{kind: drop, target: {device: ahrs}, trigger: {at_s: 1}, duration_s: 0.5, repeat: {count: 3, every_s: 2}}");
  std::vector<double> on_times;
  FaultState last = FaultState::kArmed;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * 0.01;
    b.update(t);
    const auto state = b.engine.find(id)->state;
    if (state == FaultState::kActive && last != FaultState::kActive) on_times.push_back(t);
    last = state;
  }
  ASSERT_EQ(on_times.size(), 3u);
  EXPECT_NEAR(on_times[0], 1.0, 1e-9);
  EXPECT_NEAR(on_times[1], 3.0, 1e-9);
  EXPECT_NEAR(on_times[2], 5.0, 1e-9);
  EXPECT_EQ(b.engine.find(id)->state, FaultState::kFinished);
  EXPECT_EQ(b.events.count("fault_on"), 3);
  EXPECT_EQ(b.events.count("fault_off"), 3);
}

TEST(FaultEngine, EventAndConditionTriggers) {
  FaultBench b("triggers");
  const int after = b.add("{kind: drop, target: {device: ahrs}, trigger: {after: first_command, plus_s: 0.5}}");
  const int when = b.add("{kind: drop, target: {device: gps}, trigger: {when: \"depth_m > 1\"}, duration_s: 1}");
  b.update(0.0);
  b.update(1.0);
  EXPECT_EQ(b.engine.find(after)->state, FaultState::kArmed);
  b.engine.notify("first_command", 1.2);
  b.update(1.5);
  EXPECT_EQ(b.engine.find(after)->state, FaultState::kArmed);
  b.update(1.7);
  EXPECT_EQ(b.engine.find(after)->state, FaultState::kActive);
  EXPECT_EQ(b.engine.find(when)->state, FaultState::kArmed);  // the vehicle is at the surface
  sim::InitialCondition deep;
  deep.position_ned_m = sim::Vector3(0, 0, 2);
  b.simulation.reset(deep);
  b.update(2.0);
  EXPECT_EQ(b.engine.find(when)->state, FaultState::kActive);
}

TEST(FaultEngine, ChanceZeroNeverActivates) {
  FaultBench b("chance");
  const int id = b.add("{kind: drop, target: {device: ahrs}, chance: 0, trigger: {at_s: 1}, duration_s: 1}");
  for (int k = 0; k <= 300; ++k) b.update(k * 0.01);
  EXPECT_EQ(b.engine.find(id)->activations, 1);
  EXPECT_EQ(b.engine.find(id)->state, FaultState::kFinished);
  EXPECT_EQ(b.events.count("fault_on"), 0);
  EXPECT_EQ(b.events.count("fault_skipped"), 1);
}

TEST(FaultEngine, DropProbabilityAndEveryNth) {
  FaultBench b("drop");
  b.add("{kind: drop, target: {message: AHRS_Euler}, params: {probability: 0.3}}");
  b.add("{kind: drop, target: {message: DEPTH_Data}, params: {every_nth: 4}}");
  b.update(0.0);
  int kept = 0, depth_kept = 0, others = 0;
  for (int i = 0; i < 10000; ++i) kept += static_cast<int>(out_of(b, b.frame("AHRS_Euler"), 0.01 * i).size());
  for (int i = 0; i < 100; ++i) depth_kept += static_cast<int>(out_of(b, b.frame("DEPTH_Data"), 0.01 * i).size());
  for (int i = 0; i < 100; ++i) others += static_cast<int>(out_of(b, b.frame("AHRS_Rates"), 0.01 * i).size());
  EXPECT_NEAR(kept / 10000.0, 0.7, 0.015);  // 3.3 sigma of a binomial(10000, 0.3)
  EXPECT_EQ(depth_kept, 75);
  EXPECT_EQ(others, 100);
  b.marks.sync();  // on disk: the log writer thread has written it
  std::stringstream text;
  text << std::ifstream(b.folder / "faults.log").rdbuf();
  EXPECT_NE(text.str().find("vcan0 050#"), std::string::npos);
  EXPECT_NE(text.str().find(" tx dropped fault=2:drop"), std::string::npos);
}

TEST(FaultEngine, DelayKeepsOrderPerIdOrBreaksIt) {
  FaultBench b("delay");
  b.add("{kind: delay, target: {message: DEPTH_Data}, params: {delay_s: 0.05, jitter_s: 0.02}}");
  b.update(0.0);
  double last = -1.0;
  for (int i = 0; i < 200; ++i) {
    const auto out = out_of(b, b.frame("DEPTH_Data"), 0.001 * i);  // faster than the jitter
    ASSERT_EQ(out.size(), 1u);
    EXPECT_GE(out[0].t_s - 0.001 * i, 0.05 - 1e-12);
    EXPECT_LE(out[0].t_s - 0.001 * i, 0.07 + 1e-12);
    EXPECT_GE(out[0].t_s, last);  // keep_order (the default)
    last = out[0].t_s;
    EXPECT_STREQ(out[0].action, "delayed");
  }
  FaultBench c("delay-unordered");
  c.add("{kind: delay, target: {message: DEPTH_Data}, params: {delay_s: 0.0, jitter_s: 0.02, keep_order: false}}");
  c.update(0.0);
  int inversions = 0;
  last = -1.0;
  for (int i = 0; i < 200; ++i) {
    const auto out = out_of(c, c.frame("DEPTH_Data"), 0.001 * i);
    inversions += out[0].t_s < last ? 1 : 0;
    last = out[0].t_s;
  }
  EXPECT_GT(inversions, 20);
}

TEST(FaultEngine, DuplicateReorderCorruptAndCounter) {
  FaultBench b("alter");
  b.add("{kind: duplicate, target: {message: MCU_ThrusterStatus}, params: {copies: 2}}");
  b.add("{kind: reorder, target: {message: AHRS_Accel}}");
  b.add("{kind: corrupt, target: {message: SCU_FinStatus}, params: {mode: crc}}");
  b.add("{kind: corrupt, target: {message: AHRS_Rates}, params: {mode: dlc, dlc: 5}}");
  b.add("{kind: counter, target: {message: DEPTH_Data}, params: {mode: freeze}}");
  b.update(0.0);
  EXPECT_EQ(out_of(b, b.frame("MCU_ThrusterStatus"), 0.0).size(), 3u);

  const auto first = out_of(b, b.frame("AHRS_Accel", 1), 0.0);
  EXPECT_TRUE(first.empty());  // held
  const auto pair = out_of(b, b.frame("AHRS_Accel", 2), 0.02);
  ASSERT_EQ(pair.size(), 2u);
  const auto& accel = fault_dbc().message("AHRS_Accel");
  EXPECT_EQ(can::decode_raw(accel.signal("Counter"), pair[0].frame.data.data()), 2);
  EXPECT_EQ(can::decode_raw(accel.signal("Counter"), pair[1].frame.data.data()), 1);

  const auto& fin = fault_dbc().message("SCU_FinStatus");
  const auto bad = out_of(b, b.frame("SCU_FinStatus"), 0.0);
  ASSERT_EQ(bad.size(), 1u);
  can::E2eReceiver rx;
  EXPECT_EQ(rx.check(fin, bad[0].frame), can::E2eVerdict::kBadCrc);
  EXPECT_EQ(out_of(b, b.frame("AHRS_Rates"), 0.0)[0].frame.len, 5);

  const auto& depth = fault_dbc().message("DEPTH_Data");
  can::E2eReceiver depth_rx;
  int stale = 0;
  for (std::uint8_t c = 3; c < 10; ++c) {
    const auto o = out_of(b, b.frame("DEPTH_Data", c), 0.0);
    EXPECT_EQ(can::decode_raw(depth.signal("Counter"), o[0].frame.data.data()), 3);
    stale += depth_rx.check(depth, o[0].frame) == can::E2eVerdict::kStale ? 1 : 0;
  }
  EXPECT_EQ(stale, 6);  // sealed again: the CRC is right, the counter is what is wrong
}

TEST(FaultEngine, WhereASignalHasAValueOneLblBeaconIsLost) {
  FaultBench b("beacon");
  b.add("{kind: drop, target: {message: LBL_Range, where: {BeaconId: 2}}}");
  b.update(0.0);
  const auto& m = fault_dbc().message("LBL_Range");
  int kept[4] = {0, 0, 0, 0};
  for (int beacon = 0; beacon < 4; ++beacon) {
    can::CanFrame f = can::make_frame(m);
    can::encode(m.signal("BeaconId"), beacon, f.data.data());
    can::seal(m, f, 0);
    kept[beacon] = static_cast<int>(out_of(b, f, 0.0).size());
  }
  EXPECT_EQ(kept[0], 1);
  EXPECT_EQ(kept[1], 1);
  EXPECT_EQ(kept[2], 0);
  EXPECT_EQ(kept[3], 1);
  EXPECT_THROW(b.add("{kind: drop, target: {message: LBL_Range, where: {Beacon: 2}}}"), bridge::ConfigError);
}

TEST(FaultEngine, SilenceDropoutAndBusOff) {
  FaultBench b("silence");
  b.add("{kind: dropout, target: {device: depth_sensor}}");
  b.add("{kind: silence, target: {device: GPS}}");  // by DBC node name
  b.update(0.0);
  EXPECT_TRUE(out_of(b, b.frame("DEPTH_Data"), 0.0).empty());
  EXPECT_EQ(out_of(b, b.frame("DEPTH_Heartbeat"), 0.0).size(), 1u);
  EXPECT_TRUE(out_of(b, b.frame("GPS_Heartbeat"), 0.0).empty());
  EXPECT_EQ(out_of(b, b.frame("AHRS_Euler"), 0.0).size(), 1u);
  b.add("{kind: bus_off, trigger: {at_s: 1}, duration_s: 1}", 0.5);
  b.update(1.0);
  EXPECT_TRUE(out_of(b, b.frame("AHRS_Euler"), 1.0).empty());
  std::vector<FaultedFrame> in;
  b.engine.can_in(b.frame("OBC_ThrusterCmd"), 1.0, 1e9, in);
  EXPECT_TRUE(in.empty());
  b.update(2.0);
  EXPECT_EQ(out_of(b, b.frame("AHRS_Euler"), 2.0).size(), 1u);
}

TEST(FaultEngine, InjectOnceAndFloodAtRate) {
  FaultBench b("inject");
  b.add("{kind: inject, params: {frame: \"123#DEADBEEF\"}, trigger: {at_s: 0.5}}");
  b.add("{kind: flood, params: {frame: \"7FF#00\", rate_hz: 1000}, trigger: {at_s: 1}, duration_s: 1}");
  int injected = 0, flood = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = k * 0.01;
    b.update(t);
    std::vector<FaultedFrame> out;
    b.engine.can_injections(t, t + 0.01, out);
    for (const auto& f : out) {
      if (f.frame.id == 0x123) {
        ++injected;
        EXPECT_EQ(f.frame.len, 4);
        EXPECT_EQ(f.frame.data[0], 0xDE);
      }
      if (f.frame.id == 0x7FF) ++flood;
    }
  }
  EXPECT_EQ(injected, 1);
  EXPECT_EQ(flood, 1000);
}

TEST(FaultEngine, DeviceViewsFrozenBiasDriftSpikesNoFix) {
  FaultBench b("device");
  sim::VehicleState truth;
  truth.position_ned_m = sim::Vector3(10, 20, 3);
  b.add("{kind: bias, target: {device: ahrs, field: heading_deg}, params: {value: 10}}");
  b.add("{kind: drift, target: {device: depth_sensor, field: depth_m}, params: {rate: 0.1}, trigger: {at_s: 1}}");
  b.add("{kind: gps_no_fix, target: {device: gps}}");
  b.add("{kind: frozen, target: {device: lbl_modem}}");
  b.update(0.0);
  b.update(1.0);
  truth.time_s = 3.0;
  const auto& ahrs = b.engine.truth_for("can/ahrs", truth);
  EXPECT_NEAR(ahrs.euler.psi_rad * 180.0 / std::numbers::pi, 10.0, 1e-9);
  EXPECT_NEAR(ahrs.body_to_earth(1, 0), std::sin(10.0 * std::numbers::pi / 180.0), 1e-9);  // attitude consistent
  EXPECT_NEAR(b.engine.truth_for("can/depth", truth).position_ned_m.z(), 3.0 + 0.1 * 2.0, 1e-9);
  EXPECT_GE(b.engine.truth_for("can/gps", truth).position_ned_m.z(), 100.0);
  EXPECT_EQ(&b.engine.truth_for("can/mcu", truth), &truth);  // untouched devices sample the truth itself
  // Frozen at the activation instant (the simulation's state then: the origin).
  EXPECT_NEAR(b.engine.truth_for("can/lbl", truth).position_ned_m.x(), 0.0, 1e-12);
  EXPECT_NEAR(b.engine.truth_for("can/lbl", truth).time_s, 3.0, 1e-12);

  FaultBench s("spikes");
  s.add("{kind: spikes, target: {device: depth_sensor, field: depth_m}, params: {magnitude: 5, probability: 0.1}}");
  s.update(0.0);
  int spikes = 0;
  for (int i = 0; i < 5000; ++i) {
    const double d = s.engine.truth_for("can/depth", truth).position_ned_m.z();
    if (std::abs(d - 3.0) > 1e-9) {
      EXPECT_NEAR(std::abs(d - 3.0), 5.0, 1e-9);
      ++spikes;
    }
  }
  EXPECT_NEAR(spikes / 5000.0, 0.1, 0.015);
}

TEST(FaultEngine, PhysicsFinStuckThrustAndCurrent) {
  FaultBench b("physics");
  b.add("{kind: fin_stuck, target: {fin: 1}, params: {angle_deg: 8}}");
  b.add("{kind: thrust_loss, params: {value: 0.5}}");
  const int current = b.add("{kind: current, params: {current_ned_m_s: [0.3, 0, 0]}, duration_s: 1}");
  b.update(0.0);
  sim::ActuatorSetpoints sp;
  sp.fin_angles_rad = {0.1, -0.1, 0.1, 0.1};
  sp.propeller_rpm = 1000;
  for (int i = 0; i < 200; ++i) b.step(sp);
  EXPECT_NEAR(b.simulation.actuators().fin_angles_rad[1], 8.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(b.simulation.actuators().fin_angles_rad[0], 0.1, 1e-9);
  EXPECT_NEAR(b.simulation.state().thrust_N,
              0.5 * sim::propeller_thrust_N(lauv_4fin().vehicle.propeller, b.simulation.actuators().propeller_rpm), 1e-9);
  EXPECT_NEAR(b.simulation.current_ned().x(), 0.3, 1e-12);
  b.update(1.0);  // the current fault ends: the water as it was
  b.update(1.01);
  EXPECT_EQ(b.engine.find(current)->state, FaultState::kFinished);
  b.step(sp);
  EXPECT_NEAR(b.simulation.current_ned().x(), 0.0, 1e-12);
}

TEST(FaultEngine, LeakAddsGrowingWeight) {
  FaultBench b("leak");
  b.add("{kind: leak, params: {rate_N_s: 10, max_N: 20}}");
  sim::VehicleSimulation healthy(lauv_4fin().vehicle, lauv_4fin().environment, 0.01);
  sim::InitialCondition deep;
  deep.position_ned_m = sim::Vector3(0, 0, 5);
  healthy.reset(deep);
  b.simulation.reset(deep);
  sim::ActuatorSetpoints sp;
  sp.fin_angles_rad.assign(4, 0.0);
  for (int i = 0; i < 500; ++i) {
    b.update(b.simulation.state().time_s);
    b.step(sp);
    healthy.step(sp);
  }
  // 5 s: the leak is full (20 N after 2 s); the leaking hull sinks faster than the healthy one.
  EXPECT_GT(b.simulation.state().position_ned_m.z() - healthy.state().position_ned_m.z(), 0.5);
}

TEST(FaultEngine, LeaksTogetherAreNoMoreThanAHullFullOfWater) {
  FaultBench b("leaks");
  b.add("{kind: leak, params: {rate_N_s: 100, max_N: 400}}");
  b.add("{kind: leak, params: {rate_N_s: 100, max_N: 400}}");
  b.update(0.0);
  b.update(1.0);
  EXPECT_DOUBLE_EQ(b.engine.physics_inputs().leak_N, 200.0);  // 100 N/s each for 1 s
  b.update(10.0);
  EXPECT_DOUBLE_EQ(b.engine.physics_inputs().leak_N, bridge::kMaxLeakWeight_N);  // 800 N asked
}

TEST(FaultEngine, UnknownDeviceLinkOrFinIsRefused) {
  FaultBench b("refuse");
  EXPECT_THROW(b.add("{kind: silence, target: {device: sonar}}"), std::invalid_argument);
  EXPECT_THROW(b.add("{kind: drop, target: {link: can7}}"), std::invalid_argument);
  EXPECT_THROW(b.add("{kind: fin_slow, target: {fin: 5}, params: {slew_deg_s: 1}}"), std::invalid_argument);
}

TEST(FaultEngine, SerialDropDelayTruncateAndGarbage) {
  FaultBench b("serial");
  b.add("{kind: drop, target: {device: keller}, params: {every_nth: 2}}");
  b.add("{kind: delay, target: {device: broom}, params: {delay_s: 0.2}}");
  b.add("{kind: garbage, target: {link: broom}, params: {rate_hz: 10}}");
  b.update(0.0);
  const std::uint8_t reply[10] = {0xFA, 0x49, 1, 2, 3, 4, 5, 6, 7, 8};
  int kept = 0;
  for (int i = 0; i < 10; ++i) {
    std::vector<bridge::ByteChunk> out;
    b.engine.serial_out("serial/keller", reply, sizeof reply, 0.1 * i, out);
    kept += static_cast<int>(out.size());
  }
  EXPECT_EQ(kept, 5);
  std::vector<bridge::ByteChunk> late;
  b.engine.serial_out("serial/broom", reply, sizeof reply, 1.0, late);
  ASSERT_EQ(late.size(), 1u);
  EXPECT_NEAR(late[0].t_s, 1.2, 1e-12);
  std::vector<bridge::ByteChunk> garbage;
  b.engine.serial_injections("serial/broom", 0.0, 1.0, true, garbage);
  EXPECT_EQ(garbage.size(), 10u);
  b.engine.serial_injections("serial/keller", 0.0, 1.0, true, garbage);
  EXPECT_EQ(garbage.size(), 10u);  // only the broom's line
  FaultBench t("truncate");
  t.add("{kind: corrupt, target: {device: keller}, params: {mode: truncate, keep_bytes: 3}}");
  t.update(0.0);
  std::vector<bridge::ByteChunk> cut;
  t.engine.serial_out("serial/keller", reply, sizeof reply, 0.0, cut);
  ASSERT_EQ(cut.size(), 1u);
  EXPECT_EQ(cut[0].bytes.size(), 3u);
}

TEST(FaultEngine, SameSeedSameEffects) {
  auto run = [](const char* name) {
    FaultBench b(name);
    b.add("{kind: drop, target: {message: AHRS_Euler}, params: {probability: 0.5}}");
    b.update(0.0);
    std::string pattern;
    for (int i = 0; i < 64; ++i) pattern += out_of(b, b.frame("AHRS_Euler"), 0.01 * i).empty() ? '0' : '1';
    return pattern;
  };
  EXPECT_EQ(run("seed-a"), run("seed-b"));
}

}  // namespace
}  // namespace lauv::test

namespace lauv::test {
namespace {

TEST(FaultEngine, ErrorRepliesOnlyWhereTheProtocolHasThem) {
  FaultBench b("error-reply");
  // The bench's run has no device with error replies listed: refused, naming why.
  try {
    b.add("{kind: error_reply, target: {device: keller}}");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("has no error replies"), std::string::npos) << e.what();
  }
  bridge::FaultRunInfo info = FaultBench::run_info();
  info.error_reply_devices = {"serial/keller"};
  bridge::FaultEngine engine(fault_dbc(), 1, info, b.events, b.marks);
  engine.add(bridge::parse_fault(YAML::Load("{kind: error_reply, target: {device: keller}, params: {code: 32}, duration_s: 1}"),
                                 "test", fault_dbc()),
             0.0);
  engine.update(0.0, 0.0, b.simulation.state(), b.simulation);
  auto on = engine.take_error_reply_changes();
  ASSERT_EQ(on.size(), 1u);
  EXPECT_EQ(on[0].first, "serial/keller");
  EXPECT_EQ(on[0].second, 32);
  engine.update(1.0, 1.0, b.simulation.state(), b.simulation);
  auto off = engine.take_error_reply_changes();
  ASSERT_EQ(off.size(), 1u);
  EXPECT_FALSE(off[0].second.has_value());
}

// What a link can never carry is refused when the fault is added (at load or live), naming
// the rate it needs and the rate the link has; what fits is accepted.
TEST(FaultLimits, TrafficALinkCanNeverCarryIsRefusedNamingTheRates) {
  FaultBench b("limits");
  auto error_of = [&](const std::string& yaml) -> std::string {
    try {
      b.add(yaml);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  // 8-byte frames: 135 worst-case bits each; the DBC's bus runs at 500 kbit/s (3703 frames/s).
  EXPECT_NE(error_of("{kind: flood, params: {frame: \"010#0102030405060708\", rate_hz: 100000}}")
                .find("flood of 010#0102030405060708 at 100000 Hz needs 13500000 bit/s; the bus carries 500000 bit/s, at most "
                      "3704 such frames per second"),
            std::string::npos);
  EXPECT_EQ(error_of("{kind: flood, params: {frame: \"010#0102030405060708\", rate_hz: 3700}}"), "");
  EXPECT_NE(error_of("{kind: inject, params: {frame: \"7FF#\", rate_hz: 10000}}").find("needs 550000 bit/s"), std::string::npos);
  // Serial: 2000 bytes at 100 Hz on a 115200-baud line (11520 bytes/s), one block over 4 KiB.
  const std::string block_2000 = "\"" + std::string(4000, 'A') + "\"";
  EXPECT_NE(error_of("{kind: inject, target: {link: broom}, params: {bytes: " + block_2000 + ", rate_hz: 100}}")
                .find("inject of 2000 bytes at 100 Hz needs 200000 bytes/s; the line carries 11520 bytes/s at 115200 baud"),
            std::string::npos);
  EXPECT_EQ(error_of("{kind: inject, target: {link: broom}, params: {bytes: " + block_2000 + ", rate_hz: 5}}"), "");
  EXPECT_NE(error_of("{kind: inject, target: {device: keller}, params: {bytes: \"" + std::string(10000, 'B') + "\"}}")
                .find("inject of 5000 bytes at once does not fit the line's 4096-byte buffer"),
            std::string::npos);
  // Garbage: 8.5 bytes a chunk on average; the Keller line carries 960 bytes/s at 9600 baud.
  EXPECT_NE(error_of("{kind: garbage, target: {device: keller}, params: {rate_hz: 200}}").find("needs 1700 bytes/s"),
            std::string::npos);
  EXPECT_EQ(error_of("{kind: garbage, target: {device: keller}, params: {rate_hz: 100}}"), "");
}

}  // namespace
}  // namespace lauv::test

namespace lauv::test {
namespace {

// devices_on: both with both AHRS twins wired: `ahrs` names two devices and is refused,
// naming them; each full id reaches its own twin only; `ahrs` as a link is the GX3's line.
TEST(FaultEngine, ATargetNamingTwoWiredDevicesIsRefusedAndTheFullIdIsNot) {
  FaultBench b("both-ahrs");
  bridge::FaultRunInfo info = FaultBench::run_info();
  info.serial_devices = {"serial/ahrs", "serial/umodem"};
  info.serial_baud = {{"serial/ahrs", 115200}, {"serial/umodem", 19200}};
  bridge::FaultEngine engine(fault_dbc(), 1, info, b.events, b.marks);
  const auto add = [&](const std::string& yaml) {
    return engine.add(bridge::parse_fault(YAML::Load(yaml), "s.yaml:4", fault_dbc()), 0.0);
  };
  try {
    add("{name: tilt, kind: bias, target: {device: ahrs, field: roll_deg}, params: {value: 10}}");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "fault 'tilt': device 'ahrs' is ambiguous: it names can/ahrs, serial/ahrs in this run; give the id"),
              std::string::npos)
        << e.what();
  }
  add("{name: tilt, kind: bias, target: {device: serial/ahrs, field: roll_deg}, params: {value: 10}}");
  add("{name: modem, kind: drop, target: {device: micromodem}}");  // the twin's own name still works
  const int line = add("{name: line, kind: drop, target: {link: ahrs}}");
  EXPECT_EQ(engine.find(line)->spec.target.link, "serial/ahrs");
  engine.update(0.0, 0.0, b.simulation.state(), b.simulation);
  const sim::VehicleState& truth = b.simulation.state();
  EXPECT_EQ(&engine.truth_for("can/ahrs", truth), &truth);
  EXPECT_NEAR(engine.truth_for("serial/ahrs", truth).euler.phi_rad, truth.euler.phi_rad + 10.0 * std::numbers::pi / 180.0, 1e-9);
  EXPECT_NE(engine.describe(*engine.find(2)).find("device=serial/umodem"), std::string::npos) << engine.describe(*engine.find(2));
  // CAN frames of the AHRS are not the serial line's: the link fault leaves them alone.
  std::vector<bridge::FaultedFrame> out;
  engine.can_out(b.frame("AHRS_Euler"), 0.0, 0.0, out);
  EXPECT_EQ(out.size(), 1u);
  const std::uint8_t reply[4] = {0xC8, 1, 2, 3};
  std::vector<bridge::ByteChunk> chunks;
  engine.serial_out("serial/ahrs", reply, sizeof reply, 0.0, chunks);
  EXPECT_TRUE(chunks.empty());
}

}  // namespace
}  // namespace lauv::test
