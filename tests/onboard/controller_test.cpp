#include "controller.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lauv::onboard {
namespace {

TEST(FinAllocation, MatchesDunesLauvLayout) {
  const FinAngles fins = allocate_fins(0.1, -0.05, 0.02, 0.436);
  EXPECT_DOUBLE_EQ(fins[0], -0.05 - 0.02);  // lower = dr - droll
  EXPECT_DOUBLE_EQ(fins[1], 0.1 + 0.02);    // port = ds + droll
  EXPECT_DOUBLE_EQ(fins[2], 0.1 - 0.02);    // starboard = ds - droll
  EXPECT_DOUBLE_EQ(fins[3], -0.05 + 0.02);  // upper = dr + droll
}

TEST(FinAllocation, PureCommandsMoveOnlyTheirPair) {
  const FinAngles dive = allocate_fins(0.2, 0.0, 0.0, 0.436);
  EXPECT_EQ(dive, (FinAngles{0.0, 0.2, 0.2, 0.0}));
  const FinAngles rudder = allocate_fins(0.0, 0.2, 0.0, 0.436);
  EXPECT_EQ(rudder, (FinAngles{0.2, 0.0, 0.0, 0.2}));
  const FinAngles roll = allocate_fins(0.0, 0.0, 0.1, 0.436);
  EXPECT_EQ(roll, (FinAngles{-0.1, 0.1, -0.1, 0.1}));
}

TEST(FinAllocation, EachFinIsLimited) {
  const FinAngles fins = allocate_fins(0.4, -0.5, 0.1, 0.436);
  EXPECT_DOUBLE_EQ(fins[0], -0.436);  // -0.6
  EXPECT_DOUBLE_EQ(fins[1], 0.436);   // 0.5
  EXPECT_DOUBLE_EQ(fins[2], 0.4 - 0.1);
  EXPECT_DOUBLE_EQ(fins[3], -0.4);
}

TEST(HeadingError, WrapsTheShortWayRound) {
  EXPECT_NEAR(rad_to_deg(heading_error_rad(deg_to_rad(350.0), deg_to_rad(10.0))), -20.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(heading_error_rad(deg_to_rad(10.0), deg_to_rad(350.0))), 20.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(heading_error_rad(deg_to_rad(135.0), deg_to_rad(45.0))), 90.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(heading_error_rad(deg_to_rad(-170.0), deg_to_rad(170.0))), 20.0, 1e-9);
  // Exactly opposite: +180 (the interval is (-180, 180]).
  EXPECT_NEAR(rad_to_deg(heading_error_rad(deg_to_rad(180.0), 0.0)), 180.0, 1e-9);
  EXPECT_NEAR(heading_deg_0_360(deg_to_rad(-90.0)), 270.0, 1e-9);
}

TEST(SpeedMap, OnBoardCalibrationPoints) {
  EXPECT_NEAR(rpm_for_speed(1.0), 900.0, 1e-9);
  EXPECT_NEAR(rpm_for_speed(1.3), 1150.0, 1e-9);
  EXPECT_NEAR(rpm_for_speed(1.5), 1316.67, 0.01);
  EXPECT_EQ(std::lround(rpm_for_speed(1.5)), 1317);
  EXPECT_NEAR(speed_for_rpm(900.0), 1.0, 1e-12);
  EXPECT_NEAR(speed_for_rpm(1150.0), 1.3, 1e-12);
  EXPECT_NEAR(speed_for_rpm(rpm_for_speed(0.7)), 0.7, 1e-12);
}

TEST(Pid, ProportionalIntegralAndRateDamping) {
  PidController pid({.kp = 2.0, .ki = 0.5, .kd = 0.3, .integral_limit = 10.0, .output_limit = 100.0});
  EXPECT_DOUBLE_EQ(pid.update(1.0, 0.0, 0.0), 2.0);  // no dt: no integration
  EXPECT_DOUBLE_EQ(pid.update(1.0, 0.0, 1.0), 2.5);
  EXPECT_DOUBLE_EQ(pid.update(1.0, 2.0, 1.0), 2.0 + 1.0 - 0.6);
}

TEST(Pid, AntiWindupStopsTheIntegralWhileSaturated) {
  PidController pid({.kp = 1.0, .ki = 1.0, .kd = 0.0, .integral_limit = 5.0, .output_limit = 2.0});
  // A long saturating error: the integral grows only until the output saturates.
  for (int i = 0; i < 1000; ++i) EXPECT_LE(pid.update(1.5, 0.0, 0.1), 2.0);
  EXPECT_NEAR(pid.integral_term(), 0.5, 0.1 + 1e-12);
  // When the error reverses the output leaves saturation at once instead of after unwinding.
  EXPECT_LT(pid.update(-0.5, 0.0, 0.1), 0.0);
}

TEST(Pid, IntegralContributionIsBounded) {
  PidController pid({.kp = 0.0, .ki = 1.0, .kd = 0.0, .integral_limit = 0.3, .output_limit = 10.0});
  for (int i = 0; i < 1000; ++i) pid.update(1.0, 0.0, 0.1);
  EXPECT_DOUBLE_EQ(pid.integral_term(), 0.3);
  for (int i = 0; i < 1000; ++i) pid.update(-1.0, 0.0, 0.1);
  EXPECT_DOUBLE_EQ(pid.integral_term(), -0.3);
}

// Runs the mission at 20 Hz on constant measurements up to (not including) until_s.
ControlOutput advance(MissionController& mission, Measurements& m, double until_s) {
  ControlOutput out;
  for (; m.time_s < until_s - 1e-9; m.time_s += 0.05) out = mission.update(m);
  return out;
}

TEST(Mission, PhasesReferencesAndSafeStop) {
  MissionPlan plan;
  plan.leg_duration_s = 30.0;
  const ControlGains gains;
  MissionController mission(plan, gains);
  Measurements m;
  m.time_s = 100.0;  // mission time starts at the first update, whatever the clock says
  m.depth_m = 0.07;
  auto out = mission.update(m);
  EXPECT_EQ(out.phase, MissionPhase::kDive);
  EXPECT_TRUE(out.thruster_enabled);
  EXPECT_EQ(out.rpm, 0.0);  // the propeller spins up from rest
  EXPECT_NEAR(out.depth_ref_m, 3.0, 1e-12);
  EXPECT_NEAR(rad_to_deg(out.heading_ref_rad), 45.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(out.pitch_ref_rad), -20.0, 1e-9);  // far too shallow: nose down, saturated
  EXPECT_GT(out.delta_s_rad, 0.0);                         // nose down needs positive delta_s
  EXPECT_LT(out.delta_r_rad, 0.0);                         // heading 0 -> 45: yaw to starboard

  m.time_s += 0.05;
  out = mission.update(m);
  EXPECT_NEAR(out.rpm, gains.rpm_slew_rpm_per_s * 0.05, 1e-9);
  out = advance(mission, m, 120.0);
  EXPECT_NEAR(out.rpm, rpm_for_speed(1.5), 1e-9);  // ramped up, then held

  m.depth_m = 3.0;
  m.heading_rad = deg_to_rad(45.0);
  out = advance(mission, m, 130.1);
  EXPECT_EQ(out.phase, MissionPhase::kTurn);
  EXPECT_NEAR(rad_to_deg(out.heading_ref_rad), 135.0, 1e-9);
  EXPECT_TRUE(mission.leg_metrics()[0].leg_finished);
  EXPECT_FALSE(mission.leg_metrics()[1].leg_finished);
  // The dive leg's steady-state window is its last 30 s, here the whole leg.
  EXPECT_NEAR(mission.leg_metrics()[0].window_start_s, 0.0, 1e-12);

  out = advance(mission, m, 160.1);
  EXPECT_EQ(out.phase, MissionPhase::kSurface);
  EXPECT_NEAR(rad_to_deg(out.pitch_ref_rad), plan.surface_pitch_deg, 1e-9);
  EXPECT_TRUE(out.thruster_enabled);
  EXPECT_GT(out.rpm, 0.0);
  // Heading 45 against a reference of 135 for the whole turn leg.
  EXPECT_NEAR(mission.leg_metrics()[1].heading_error_max_deg, 90.0, 1e-9);
  EXPECT_NEAR(mission.leg_metrics()[1].depth_error_max_m, 0.0, 1e-12);

  m.depth_m = 0.4;
  out = advance(mission, m, m.time_s + 0.05);
  EXPECT_EQ(out.phase, MissionPhase::kCompleted);
  EXPECT_TRUE(mission.completed());
  EXPECT_FALSE(out.thruster_enabled);
  EXPECT_EQ(out.rpm, 0.0);
  EXPECT_EQ(out.fin_angles_rad, (FinAngles{}));
}

TEST(Mission, StopLeavesThrusterOffAndFinsCentred) {
  MissionController mission(MissionPlan{}, ControlGains{});
  Measurements m;
  m.roll_rad = 0.3;
  EXPECT_TRUE(mission.update(m).thruster_enabled);
  mission.stop();
  m.time_s = 0.05;
  const auto out = mission.update(m);
  EXPECT_EQ(out.phase, MissionPhase::kStopped);
  EXPECT_FALSE(out.thruster_enabled);
  EXPECT_EQ(out.fin_angles_rad, (FinAngles{}));
  EXPECT_FALSE(mission.completed());
}

TEST(Mission, RollStabilisationOpposesTheHeel) {
  MissionController mission(MissionPlan{}, ControlGains{});
  Measurements m;
  m.roll_rad = deg_to_rad(-10.0);  // port down, as the propeller torque heels it
  const auto out = mission.update(m);
  EXPECT_GT(out.delta_roll_rad, 0.0);  // positive roll moment back to level
}

}  // namespace
}  // namespace lauv::onboard
