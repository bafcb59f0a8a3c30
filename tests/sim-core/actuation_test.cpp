#include "actuation.h"

#include <gtest/gtest.h>

#include "vehicle_fixture.h"

namespace lauv::sim {
namespace {

constexpr double kU = 1.55;

Vector6 fins_force(const VehicleParams& p, const std::vector<double>& angles) {
  return fin_force(p.tail, fin_geometry(p.tail), angles, kU);
}

TEST(Actuation, CrossTailPairsReproduceThePapersCoefficients) {
  const auto& p = test::lauv_4fin().vehicle;
  const FinMixer mixer(p.tail);
  const double u2 = kU * kU;
  // delta_s: Z = -19.2 u^2 ds (Z_uuds), M = -7.7 u^2 ds (M_uuds), nothing else.
  const Vector6 dive = fins_force(p, mixer.mix(0.1, 0.0, 0.0));
  EXPECT_NEAR(dive(2), -19.2 * u2 * 0.1, 1e-9);
  EXPECT_NEAR(dive(4), -7.7 * u2 * 0.1, 1e-4);
  EXPECT_NEAR(dive(0), 0.0, 1e-12);
  EXPECT_NEAR(dive(1), 0.0, 1e-12);
  EXPECT_NEAR(dive(3), 0.0, 1e-12);
  EXPECT_NEAR(dive(5), 0.0, 1e-12);
  // delta_r: Y = +19.2 u^2 dr (Y_uudr), N = -7.7 u^2 dr (N_uudr).
  const Vector6 rudder = fins_force(p, mixer.mix(0.0, 0.1, 0.0));
  EXPECT_NEAR(rudder(1), 19.2 * u2 * 0.1, 1e-9);
  EXPECT_NEAR(rudder(5), -7.7 * u2 * 0.1, 1e-4);
  EXPECT_NEAR(rudder(2), 0.0, 1e-12);
  EXPECT_NEAR(rudder(3), 0.0, 1e-12);
}

TEST(Actuation, CrossTailMixingIsDunesAllocation) {
  const auto& p = test::lauv_4fin().vehicle;
  const FinMixer mixer(p.tail);
  // Servo order lower, port, starboard, upper: pitch on 1 and 2, yaw on 0 and 3,
  // roll +a on 1 and 3, -a on 0 and 2.
  const auto fins = mixer.mix(0.05, 0.02, 0.01);
  ASSERT_EQ(fins.size(), 4u);
  EXPECT_NEAR(fins[0], 0.02 - 0.01, 1e-12);
  EXPECT_NEAR(fins[1], 0.05 + 0.01, 1e-12);
  EXPECT_NEAR(fins[2], 0.05 - 0.01, 1e-12);
  EXPECT_NEAR(fins[3], 0.02 + 0.01, 1e-12);
}

TEST(Actuation, DifferentialDeflectionRollsWithoutNetForce) {
  const auto& p = test::lauv_4fin().vehicle;
  const FinMixer mixer(p.tail);
  const Vector6 roll = fins_force(p, mixer.mix(0.0, 0.0, 0.1));
  // Four fins, 9.6 u^2 * 0.1 each at 0.11 m from the axis.
  EXPECT_NEAR(roll(3), 4 * 9.6 * kU * kU * 0.1 * 0.11, 1e-9);
  EXPECT_NEAR(roll.head<3>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(roll(4), 0.0, 1e-12);
  EXPECT_NEAR(roll(5), 0.0, 1e-12);
  // Enough authority to hold roll against the propeller torque at 1.55 m/s (-0.06 * 9.57 N m)
  // within the allocator's 25 deg.
  EXPECT_GT(4 * 9.6 * kU * kU * 0.436 * 0.11, 0.06 * 9.57);
}

TEST(Actuation, ThreeFinTailGivesTheSamePitchAndYawEffect) {
  const auto& p4 = test::lauv_4fin().vehicle;
  const auto& p3 = test::lauv_3fin().vehicle;
  const FinMixer m4(p4.tail), m3(p3.tail);
  for (auto [ds, dr, da] : {std::tuple{0.1, 0.0, 0.0}, {0.0, 0.1, 0.0}, {0.05, -0.03, 0.02}}) {
    const Vector6 f4 = fins_force(p4, m4.mix(ds, dr, da));
    const Vector6 f3 = fins_force(p3, m3.mix(ds, dr, da));
    EXPECT_NEAR((f4 - f3).norm(), 0.0, 1e-9) << ds << " " << dr << " " << da;
  }
  // One vertical fin on top: its lone rudder deflection also rolls, which the mixer cancels
  // with the lower pair; the lower fins are deflected by 1/cos(30 deg) of the pair angle.
  const auto fins = m3.mix(0.1, 0.0, 0.0);
  ASSERT_EQ(fins.size(), 3u);
  EXPECT_NEAR(fins[0], 0.0, 1e-12);
  EXPECT_NEAR(std::abs(fins[1]), 0.1 / std::cos(std::numbers::pi / 6), 1e-9);
}

TEST(Actuation, PropellerThrustCurveAndRollMoment) {
  PropellerParams prop = test::lauv_4fin().vehicle.propeller;
  EXPECT_GT(propeller_thrust_N(prop, 1000.0), 0.0);
  EXPECT_NEAR(propeller_thrust_N(prop, -1000.0), -propeller_thrust_N(prop, 1000.0), 1e-12);
  const Vector6 tau = propeller_force(prop, 10.0);
  EXPECT_DOUBLE_EQ(tau(0), 10.0);
  EXPECT_DOUBLE_EQ(tau(3), -0.6);
  prop.roll_moment_enabled = false;
  EXPECT_DOUBLE_EQ(propeller_force(prop, 10.0)(3), 0.0);
}

}  // namespace
}  // namespace lauv::sim
