#include "actuator_dynamics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vehicle_fixture.h"

namespace lauv::sim {
namespace {

TEST(ActuatorDynamics, ServoSlewsAtItsRateAndStopsAtTheLimit) {
  const auto& p = test::lauv_4fin().vehicle;
  const ActuatorDynamics dyn(p);
  ActuatorState s = dyn.initial_state();
  ActuatorSetpoints sp;
  sp.fin_angles_rad = {1.0, -0.1, 0.0, 0.0};  // 1 rad is beyond the 25 deg stop
  dyn.advance(sp, 0.01, s);
  const double step = 300.0 * std::numbers::pi / 180.0 * 0.01;
  EXPECT_NEAR(s.fin_angles_rad[0], step, 1e-12);
  EXPECT_NEAR(s.fin_angles_rad[1], -step, 1e-12);
  for (int i = 0; i < 100; ++i) dyn.advance(sp, 0.01, s);
  EXPECT_NEAR(s.fin_angles_rad[0], 25.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(s.fin_angles_rad[1], -0.1, 1e-12);
}

TEST(ActuatorDynamics, FaultsJamSlowStopAndReverse) {
  const auto& p = test::lauv_4fin().vehicle;
  const ActuatorDynamics dyn(p);
  ActuatorState s = dyn.initial_state();
  ActuatorSetpoints sp;
  sp.fin_angles_rad = {0.2, 0.2, 0.2, 0.2};
  sp.propeller_rpm = 1000.0;
  ActuatorFaults f;
  f.fins.resize(4);
  f.fins[0].stuck_rad = -0.05;
  f.fins[1].slew_rate_rad_s = 0.5;
  f.motor_reversed = true;
  EXPECT_TRUE(f.any());
  for (int i = 0; i < 10; ++i) dyn.advance(sp, 0.01, s, f);
  EXPECT_DOUBLE_EQ(s.fin_angles_rad[0], -0.05);        // jammed where it is told nothing
  EXPECT_NEAR(s.fin_angles_rad[1], 0.5 * 0.1, 1e-12);  // 0.5 rad/s for 0.1 s
  EXPECT_NEAR(s.fin_angles_rad[2], 0.2, 1e-12);        // healthy servo at 300 deg/s
  EXPECT_LT(s.propeller_rpm, 0.0);
  f.motor_reversed = false;
  f.motor_dead = true;
  for (int i = 0; i < 2000; ++i) dyn.advance(sp, 0.01, s, f);
  EXPECT_NEAR(s.propeller_rpm, 0.0, 1e-6);
  EXPECT_FALSE(ActuatorFaults{}.any());
}

TEST(ActuatorDynamics, MotorIsAFirstOrderLag) {
  const auto& p = test::lauv_4fin().vehicle;
  const ActuatorDynamics dyn(p);
  ActuatorState s = dyn.initial_state();
  ActuatorSetpoints sp;
  sp.propeller_rpm = 1000.0;
  const int steps = static_cast<int>(std::round(p.propeller.motor_time_constant_s / 0.001));
  for (int i = 0; i < steps; ++i) dyn.advance(sp, 0.001, s);
  EXPECT_NEAR(s.propeller_rpm, 1000.0 * (1.0 - std::exp(-1.0)), 0.5);
  sp.propeller_rpm = 1e6;  // saturates at max_rpm
  for (int i = 0; i < 10000; ++i) dyn.advance(sp, 0.01, s);
  EXPECT_NEAR(s.propeller_rpm, p.propeller.max_rpm, 1e-6);
}

}  // namespace
}  // namespace lauv::sim
