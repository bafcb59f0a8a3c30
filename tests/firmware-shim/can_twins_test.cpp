#include <gtest/gtest.h>

#include <cmath>

#include "acoustic_propagation.h"
#include "lbl_modem_twin.h"
#include "motor_controller_twin.h"
#include "sensor_twins.h"
#include "servo_controller_twin.h"
#include "twin_harness.h"

namespace lauv::test {
namespace {

shim::SensorDeviceParams no_jitter() {
  shim::SensorDeviceParams p;
  p.common.timer_jitter_s = 0.0;
  return p;
}

TEST(CanTwins, BootPhaseThenPeriodicFramesAtTheirDbcRate) {
  RecordingSink sink;
  TwinWorld world;
  shim::SensorDeviceParams params;  // default jitter 0.2 ms, boot 1 s
  shim::AhrsTwin ahrs(lauv_dbc(), params, lauv_4fin().sensors.ahrs, world.environment, 1, &sink);
  run_twin(ahrs, world, sink, 0.0, 11.0);
  const auto& db = lauv_dbc();
  // Heartbeats at 1 Hz from power-on: Booting during the first second, then Operational.
  const auto beats = sink.of(db.message("AHRS_Heartbeat"));
  ASSERT_EQ(beats.size(), 11u);
  EXPECT_EQ(signal_of(beats[0], "AHRS_Heartbeat", "State"), 0.0);
  EXPECT_EQ(signal_of(beats[1], "AHRS_Heartbeat", "State"), 1.0);
  EXPECT_EQ(signal_of(beats[10], "AHRS_Heartbeat", "Uptime"), 10.0);
  // No data while booting; then 50 Hz within the timer jitter, never drifting.
  const auto euler = sink.of(db.message("AHRS_Euler"));
  ASSERT_FALSE(euler.empty());
  EXPECT_GE(euler.front().t_s, 1.0);
  EXPECT_EQ(euler.size(), 499u);  // 1.02 .. 10.98 s
  for (size_t i = 0; i < euler.size(); ++i) EXPECT_NEAR(euler[i].t_s, 1.02 + 0.02 * static_cast<double>(i), 0.0002 + 1e-9);
  EXPECT_EQ(sink.of(db.message("AHRS_MagField")).size(), 99u);  // 10 Hz
  // Rolling counters and valid CRCs on every frame.
  can::E2eReceiver rx;
  for (const auto& f : euler) EXPECT_EQ(rx.check(db.message("AHRS_Euler"), f.frame), can::E2eVerdict::kOk);
  EXPECT_EQ(rx.lost_frames(), 0u);
}

TEST(CanTwins, AhrsReportsTruthWithinTheSignalResolution) {
  RecordingSink sink;
  TwinWorld world;
  sim::AhrsParams noise_free;
  world.truth.euler = {-0.2, 0.1, 2.5};
  world.truth.body_to_earth = sim::rotation_from_euler(world.truth.euler);
  world.truth.nu << 1.2, 0, 0, 0.01, -0.02, 0.03;
  shim::AhrsTwin ahrs(lauv_dbc(), no_jitter(), noise_free, world.environment, 1, &sink);
  run_twin(ahrs, world, sink, 0.0, 1.1);
  const auto e = sink.of(lauv_dbc().message("AHRS_Euler")).back();
  EXPECT_NEAR(signal_of(e, "AHRS_Euler", "Roll"), -0.2, 0.5e-4);
  EXPECT_NEAR(signal_of(e, "AHRS_Euler", "Pitch"), 0.1, 0.5e-4);
  EXPECT_NEAR(signal_of(e, "AHRS_Euler", "Yaw"), 2.5, 0.5e-4);
  // What it encoded, as it tells a live view (degrees).
  EXPECT_NEAR(sink.measurements.at("ahrs/roll_deg"), -0.2 * 180 / M_PI, 1e-6);
  EXPECT_NEAR(sink.measurements.at("ahrs/pitch_deg"), 0.1 * 180 / M_PI, 1e-6);
  EXPECT_NEAR(sink.measurements.at("ahrs/heading_deg"), 2.5 * 180 / M_PI, 1e-6);
  const auto r = sink.of(lauv_dbc().message("AHRS_Rates")).back();
  EXPECT_NEAR(signal_of(r, "AHRS_Rates", "YawRate"), 0.03, 0.5e-4);
  const auto a = sink.of(lauv_dbc().message("AHRS_Accel")).back();
  const sim::Vector3 g_body = world.truth.body_to_earth.transpose() * sim::Vector3(0, 0, 9.81);
  EXPECT_NEAR(signal_of(a, "AHRS_Accel", "AccelZ"), -g_body.z() + 0.0, 0.05);  // + centripetal terms, tiny
}

TEST(CanTwins, MotorControllerFollowsClampsAndWatchdog) {
  RecordingSink sink;
  TwinWorld world;
  shim::MotorControllerParams p;
  p.common.timer_jitter_s = 0.0;
  shim::MotorControllerTwin mcu(lauv_dbc(), p, 1, &sink);
  run_twin(mcu, world, sink, 0.0, 1.5);
  auto w = world.view();
  // While booting nothing is obeyed; afterwards the set-point reaches the motor.
  mcu.receive(command("OBC_ThrusterCmd", {{"RpmSetpoint", 1000}, {"Enable", 1}}, 0), 1.5, w);
  EXPECT_DOUBLE_EQ(world.setpoints.propeller_rpm, 1000.0);
  // Beyond the limit: clamped, and the status says so.
  mcu.receive(command("OBC_ThrusterCmd", {{"RpmSetpoint", 3500}, {"Enable", 1}}, 1), 1.6, w);
  EXPECT_DOUBLE_EQ(world.setpoints.propeller_rpm, 2500.0);
  world.actuators.propeller_rpm = 1234.0;
  sink.frames.clear();
  run_twin(mcu, world, sink, 1.6, 1.75);
  auto status = sink.of(lauv_dbc().message("MCU_ThrusterStatus"));
  ASSERT_FALSE(status.empty());
  EXPECT_EQ(signal_of(status.back(), "MCU_ThrusterStatus", "ActualRpm"), 1234.0);
  EXPECT_EQ(signal_of(status.back(), "MCU_ThrusterStatus", "FaultSetpointClamped"), 1.0);
  EXPECT_EQ(signal_of(status.back(), "MCU_ThrusterStatus", "FaultWatchdog"), 0.0);
  EXPECT_NEAR(signal_of(status.back(), "MCU_ThrusterStatus", "Current"), 0.05 + 9.6e-7 * 1234.0 * 1234.0, 0.01);
  // Commands stop: after 0.5 s the motor is commanded to zero and the fault bit is set.
  run_twin(mcu, world, sink, 1.75, 2.09);
  EXPECT_DOUBLE_EQ(world.setpoints.propeller_rpm, 2500.0);
  run_twin(mcu, world, sink, 2.09, 2.3);
  EXPECT_DOUBLE_EQ(world.setpoints.propeller_rpm, 0.0);
  EXPECT_TRUE(mcu.watchdog_tripped());
  status = sink.of(lauv_dbc().message("MCU_ThrusterStatus"));
  EXPECT_EQ(signal_of(status.back(), "MCU_ThrusterStatus", "FaultWatchdog"), 1.0);
  EXPECT_TRUE(sink.has_event("watchdog"));
}

TEST(CanTwins, BadFramesAreCountedAndIgnored) {
  RecordingSink sink;
  TwinWorld world;
  shim::MotorControllerTwin mcu(lauv_dbc(), shim::MotorControllerParams{}, 1, &sink);
  run_twin(mcu, world, sink, 0.0, 1.2);
  auto w = world.view();
  mcu.receive(command("OBC_ThrusterCmd", {{"RpmSetpoint", 800}, {"Enable", 1}}, 3), 1.2, w);
  ASSERT_DOUBLE_EQ(world.setpoints.propeller_rpm, 800.0);
  can::CanFrame corrupted = command("OBC_ThrusterCmd", {{"RpmSetpoint", 1800}, {"Enable", 1}}, 4);
  corrupted.data[0] ^= 0x01;
  mcu.receive(corrupted, 1.21, w);
  can::CanFrame repeat = command("OBC_ThrusterCmd", {{"RpmSetpoint", 1800}, {"Enable", 1}}, 3);  // counter not advanced
  mcu.receive(repeat, 1.22, w);
  can::CanFrame short_frame = command("OBC_ThrusterCmd", {{"RpmSetpoint", 1800}, {"Enable", 1}}, 5);
  short_frame.len = 4;
  mcu.receive(short_frame, 1.23, w);
  EXPECT_DOUBLE_EQ(world.setpoints.propeller_rpm, 800.0);
  EXPECT_EQ(mcu.counters().bad_crc, 1u);
  EXPECT_EQ(mcu.counters().stale, 1u);
  EXPECT_EQ(mcu.counters().wrong_length, 1u);
  // A counter jump is accepted but counted as lost commands.
  mcu.receive(command("OBC_ThrusterCmd", {{"RpmSetpoint", 900}, {"Enable", 1}}, 7), 1.24, w);
  EXPECT_DOUBLE_EQ(world.setpoints.propeller_rpm, 900.0);
  EXPECT_EQ(mcu.counters().lost_commands, 3u);
  EXPECT_TRUE(sink.has_event("bad_frame"));
}

TEST(CanTwins, ServoControllerClampsAndReportsActualAngles) {
  RecordingSink sink;
  TwinWorld world;
  shim::ServoControllerTwin scu(lauv_dbc(), shim::ServoControllerParams{}, 4, 1, &sink);
  run_twin(scu, world, sink, 0.0, 1.2);
  auto w = world.view();
  scu.receive(command("OBC_FinCmd", {{"Fin0Angle", 0.1}, {"Fin1Angle", -0.2}, {"Fin2Angle", 0.6}, {"Fin3Angle", 0.0}}, 0), 1.2, w);
  ASSERT_EQ(world.setpoints.fin_angles_rad.size(), 4u);
  EXPECT_NEAR(world.setpoints.fin_angles_rad[0], 0.1, 1e-9);
  EXPECT_NEAR(world.setpoints.fin_angles_rad[1], -0.2, 1e-9);
  EXPECT_NEAR(world.setpoints.fin_angles_rad[2], 0.4363, 1e-9);  // clamped
  world.actuators.fin_angles_rad = {0.05, -0.1, 0.3, 0.0};
  sink.frames.clear();
  run_twin(scu, world, sink, 1.2, 1.3);
  const auto status = sink.of(lauv_dbc().message("SCU_FinStatus"));
  ASSERT_FALSE(status.empty());
  EXPECT_NEAR(signal_of(status.back(), "SCU_FinStatus", "Fin2Actual"), 0.3, 0.00025);
  EXPECT_EQ(signal_of(status.back(), "SCU_FinStatus", "FaultClampedMask"), 4.0);
}

TEST(CanTwins, DepthSensorReportsPressureFromDepth) {
  RecordingSink sink;
  TwinWorld world;
  world.truth.position_ned_m.z() = 12.0;
  shim::DepthSensorTwin depth(lauv_dbc(), no_jitter(), sim::DepthSensorParams{}, world.environment, 1, &sink);
  run_twin(depth, world, sink, 0.0, 1.2);
  const auto f = sink.of(lauv_dbc().message("DEPTH_Data")).back();
  EXPECT_NEAR(signal_of(f, "DEPTH_Data", "Pressure"), 101325.0 + 1025 * 9.81 * 12.0, 1.0);
  EXPECT_NEAR(signal_of(f, "DEPTH_Data", "Depth"), 12.0, 0.01);
  EXPECT_NEAR(sink.measurements.at("depth_sensor/depth_m"), signal_of(f, "DEPTH_Data", "Depth"), 0.01);
  EXPECT_NEAR(signal_of(f, "DEPTH_Data", "Temperature"), 18.0 - 0.05 * 12.0, 0.02);
}

TEST(CanTwins, GpsHasAFixOnlyAtTheSurface) {
  RecordingSink sink;
  TwinWorld world;
  sim::GpsParams gps_params = lauv_4fin().sensors.gps;
  gps_params.horizontal_position_m = sim::NoiseParams{};
  shim::GpsTwin gps(lauv_dbc(), no_jitter(), gps_params, world.environment, 1, &sink);
  run_twin(gps, world, sink, 0.0, 4.5);  // submerged at 5 m
  for (const auto& f : sink.of(lauv_dbc().message("GPS_FixLatitude"))) EXPECT_EQ(signal_of(f, "GPS_FixLatitude", "FixType"), 0.0);
  world.truth.position_ned_m = sim::Vector3(100.0, 0.0, 0.07);  // afloat
  sink.frames.clear();
  run_twin(gps, world, sink, 4.5, 10.5);
  const auto lat = sink.of(lauv_dbc().message("GPS_FixLatitude"));
  const auto lon = sink.of(lauv_dbc().message("GPS_FixLongitude"));
  ASSERT_EQ(lat.size(), 6u);
  ASSERT_EQ(lon.size(), 6u);
  EXPECT_EQ(signal_of(lat.front(), "GPS_FixLatitude", "FixType"), 0.0);  // reacquiring
  EXPECT_EQ(signal_of(lat.back(), "GPS_FixLatitude", "FixType"), 3.0);
  double expected_lat, expected_lon;
  sim::ned_to_geodetic(world.environment, 100.0 - 0.1, 0.0, expected_lat, expected_lon);
  EXPECT_NEAR(signal_of(lat.back(), "GPS_FixLatitude", "Latitude"), expected_lat, 1e-7);
  EXPECT_NEAR(signal_of(lon.back(), "GPS_FixLongitude", "Longitude"), expected_lon, 1e-7);
  // Both halves of a fix carry the same counter.
  EXPECT_EQ(signal_of(lat.back(), "GPS_FixLatitude", "Counter"), signal_of(lon.back(), "GPS_FixLongitude", "Counter"));
}

// An LBL modem without timer jitter or timing noise.
shim::LblModemParams noiseless_lbl() {
  shim::LblModemParams p;
  p.common.timer_jitter_s = 0.0;
  p.timing_noise_s = 0.0;
  return p;
}

// Boots it (2 s) and pings the beacons of the mask at t = 2 s.
void boot_and_ping(shim::LblModemTwin& lbl, TwinWorld& world, RecordingSink& sink, unsigned mask) {
  run_twin(lbl, world, sink, 0.0, 2.0);
  auto w = world.view();
  lbl.receive(command("OBC_LblPingReq", {{"BeaconMask", static_cast<double>(mask)}}, 0), 2.0, w);
}

TEST(CanTwins, LblRepliesAfterTheTwoWayTravelTime) {
  RecordingSink sink;
  TwinWorld world;
  world.environment.lbl_beacons = {{0, sim::Vector3(300.0, 0.0, 5.0)}, {1, sim::Vector3(0.0, 600.0, 5.0)}, {2, sim::Vector3(0, 0, 0)}};
  shim::LblModemTwin lbl(lauv_dbc(), noiseless_lbl(), 1, &sink);
  boot_and_ping(lbl, world, sink, 0b011);
  run_twin(lbl, world, sink, 2.0, 4.0);
  const auto replies = sink.of(lauv_dbc().message("LBL_Range"));
  ASSERT_EQ(replies.size(), 2u);  // beacon 2 was not asked
  const double t0 = 2 * 300.0 / 1500.0 + 0.0125, t1 = 2 * 600.0 / 1500.0 + 0.0125;
  EXPECT_EQ(signal_of(replies[0], "LBL_Range", "BeaconId"), 0.0);
  EXPECT_NEAR(replies[0].t_s, 2.0 + t0, 1e-9);
  EXPECT_NEAR(signal_of(replies[0], "LBL_Range", "TravelTime"), t0, 1e-6);
  EXPECT_EQ(signal_of(replies[1], "LBL_Range", "BeaconId"), 1.0);
  EXPECT_NEAR(replies[1].t_s, 2.0 + t1, 1e-9);
  EXPECT_NEAR(signal_of(replies[1], "LBL_Range", "TravelTime"), t1, 1e-6);
}

// The reply meets the vehicle where it has moved to (sim-core's one acoustic model, which the
// serial Micro-Modem hears by too): running away from the beacon, the two-way time is longer
// than the range at the query says.
TEST(CanTwins, LblRangeIsToWhereTheVehicleIsWhenTheReplyArrives) {
  RecordingSink sink;
  TwinWorld world;
  world.environment.lbl_beacons = {{0, sim::Vector3(300.0, 0.0, 5.0)}};
  world.truth.position_ned_m = sim::Vector3(0.0, 0.0, 5.0);
  const shim::LblModemParams p = noiseless_lbl();
  shim::LblModemTwin lbl(lauv_dbc(), p, 1, &sink);
  boot_and_ping(lbl, world, sink, 0b1);
  const double speed_m_s = 2.0, dt = 0.01;  // south, away from the beacon
  const auto position = [&](double t) { return sim::Vector3(-speed_m_s * (t - 2.0), 0.0, 5.0); };
  sim::BeaconRoundTrip expected;
  expected.beacon_ned_m = sim::Vector3(300.0, 0.0, 5.0);
  expected.t_query_s = 2.0;
  expected.turnaround_s = p.turnaround_s;
  for (int k = 0; k < 100; ++k) {
    const double t = 2.0 + k * dt;
    world.truth.time_s = t;
    world.truth.position_ned_m = position(t);
    shim::DeviceWorld view = world.view();
    if (lbl.next_deadline_s() < t + dt) lbl.run_due(t, t + dt, view, sink);
    expected.propagate(t + dt, position(t), world.environment.sound_speed_m_s, p.max_range_m);
  }
  const auto replies = sink.of(lauv_dbc().message("LBL_Range"));
  ASSERT_EQ(replies.size(), 1u);
  ASSERT_TRUE(expected.arrived);
  const double travel_s = signal_of(replies[0], "LBL_Range", "TravelTime");
  EXPECT_NEAR(travel_s, expected.t_arrival_s - 2.0, 1e-6);
  EXPECT_NEAR(replies[0].t_s, expected.t_arrival_s, 1e-9);
  // 0.4125 s standing still; ~0.41 s x 2 m/s further for the reply to come back.
  EXPECT_NEAR(travel_s - (2 * 300.0 / 1500.0 + 0.0125), 0.41 * speed_m_s / 1500.0, 2e-5);
}

TEST(CanTwins, NodeCommandsResetAndChangeTheReportPeriod) {
  RecordingSink sink;
  TwinWorld world;
  shim::DepthSensorTwin depth(lauv_dbc(), no_jitter(), sim::DepthSensorParams{}, world.environment, 1, &sink);
  run_twin(depth, world, sink, 0.0, 2.0);
  auto w = world.view();
  depth.receive(command("OBC_NodeCmd", {{"TargetNode", 4}, {"Command", 2}, {"ReportPeriod", 0.05}}, 0), 2.0, w);
  sink.frames.clear();
  run_twin(depth, world, sink, 2.0, 3.0);
  EXPECT_EQ(sink.of(lauv_dbc().message("DEPTH_Data")).size(), 19u);  // 20 Hz now: 2.05 .. 2.95 s
  depth.receive(command("OBC_NodeCmd", {{"TargetNode", 3}, {"Command", 1}}, 1), 3.0, w);  // another node: ignored
  EXPECT_EQ(depth.state(), shim::NodeState::kOperational);
  depth.receive(command("OBC_NodeCmd", {{"TargetNode", 255}, {"Command", 1}}, 2), 3.0, w);  // all nodes: reset
  EXPECT_EQ(depth.state(), shim::NodeState::kBooting);
  sink.frames.clear();
  run_twin(depth, world, sink, 3.0, 3.9);
  EXPECT_TRUE(sink.of(lauv_dbc().message("DEPTH_Data")).empty());  // booting again
  EXPECT_EQ(signal_of(sink.of(lauv_dbc().message("DEPTH_Heartbeat")).front(), "DEPTH_Heartbeat", "State"), 0.0);
}

}  // namespace
}  // namespace lauv::test
