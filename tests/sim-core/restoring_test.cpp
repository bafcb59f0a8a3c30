#include "restoring.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vehicle_fixture.h"

namespace lauv::sim {
namespace {

TEST(Restoring, SubmergedIsThePapersG) {
  const auto& c = test::lauv_4fin();
  const double w = 176.0, b = 177.0, zg = 0.01;
  for (double phi : {-0.5, 0.0, 0.3})
    for (double theta : {-0.6, 0.0, 0.4}) {
      const RestoringResult r = restoring_force(c.vehicle, c.environment, 10.0, rotation_from_euler({phi, theta, 0.7}));
      Vector6 g;  // the paper's g(eta); the force on the vehicle is -g
      g << (w - b) * std::sin(theta), -(w - b) * std::cos(theta) * std::sin(phi), -(w - b) * std::cos(theta) * std::cos(phi),
          zg * w * std::cos(theta) * std::sin(phi), zg * w * std::sin(theta), 0.0;
      EXPECT_NEAR((r.force_body + g).norm(), 0.0, 1e-12) << phi << " " << theta;
      EXPECT_DOUBLE_EQ(r.submerged_fraction, 1.0);
    }
}

TEST(Restoring, SectionFraction) {
  EXPECT_DOUBLE_EQ(submerged_section_fraction(0.1, 0.075), 1.0);
  EXPECT_DOUBLE_EQ(submerged_section_fraction(-0.1, 0.075), 0.0);
  EXPECT_NEAR(submerged_section_fraction(0.0, 0.075), 0.5, 1e-12);
  EXPECT_NEAR(submerged_section_fraction(0.03, 0.075) + submerged_section_fraction(-0.03, 0.075), 1.0, 1e-12);
}

TEST(Restoring, EmergedHullLosesBuoyancy) {
  const auto& c = test::lauv_4fin();
  const Matrix3 level = Matrix3::Identity();
  // CB at the waterline: half the hull is dry, so the net force is downward (weight wins).
  const RestoringResult half = restoring_force(c.vehicle, c.environment, 0.0, level);
  EXPECT_NEAR(half.submerged_fraction, 0.5, 1e-9);
  EXPECT_NEAR(half.force_body(2), 176.0 - 0.5 * 177.0, 1e-9);
  // Deep enough: slightly buoyant (-1 N, up).
  EXPECT_NEAR(restoring_force(c.vehicle, c.environment, 0.2, level).force_body(2), -1.0, 1e-9);
  // Nose up at the surface: the dry nose gives a nose-down buoyancy moment.
  const RestoringResult pitched = restoring_force(c.vehicle, c.environment, 0.0, rotation_from_euler({0, 0.2, 0}));
  EXPECT_LT(pitched.force_body(4), -176.0 * 0.01 * std::sin(0.2));
}

}  // namespace
}  // namespace lauv::sim
