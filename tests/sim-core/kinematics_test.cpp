#include "kinematics.h"

#include <gtest/gtest.h>

#include <numbers>

namespace lauv::sim {
namespace {

TEST(Kinematics, EulerRoundTripAndOrthonormal) {
  for (double phi : {-1.2, -0.1, 0.0, 0.7})
    for (double theta : {-1.4, -0.3, 0.0, 0.5, 1.3})
      for (double psi : {-3.0, -1.0, 0.0, 2.0, 3.1}) {
        const Matrix3 r = rotation_from_euler({phi, theta, psi});
        EXPECT_NEAR((r * r.transpose() - Matrix3::Identity()).norm(), 0.0, 1e-12);
        EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
        const EulerAngles back = euler_from_rotation(r);
        EXPECT_NEAR(back.phi_rad, phi, 1e-12);
        EXPECT_NEAR(back.theta_rad, theta, 1e-12);
        EXPECT_NEAR(back.psi_rad, psi, 1e-12);
      }
}

TEST(Kinematics, PitchUpTurnsTheNoseUp) {
  // theta > 0 (nose up): the body x axis points up, i.e. negative z in NED.
  const Matrix3 r = rotation_from_euler({0.0, 0.3, 0.0});
  EXPECT_NEAR((r * Vector3::UnitX()).z(), -std::sin(0.3), 1e-12);
  // psi = 90 deg: the nose points east.
  const Matrix3 east = rotation_from_euler({0.0, 0.0, std::numbers::pi / 2});
  EXPECT_NEAR((east * Vector3::UnitX()).y(), 1.0, 1e-12);
}

TEST(Kinematics, EulerRateMatrixMatchesRotationDerivative) {
  // d/dt R = R S(omega): integrate Euler rates from J2 and compare with a rotation step.
  const EulerAngles e{0.3, -0.4, 1.1};
  const Vector3 omega(0.2, -0.1, 0.35);
  const double h = 1e-6;
  const Vector3 rates = euler_rate_matrix(e) * omega;
  const EulerAngles next{e.phi_rad + h * rates.x(), e.theta_rad + h * rates.y(), e.psi_rad + h * rates.z()};
  const Matrix3 r_dot_numeric = (rotation_from_euler(next) - rotation_from_euler(e)) / h;
  const Matrix3 r_dot = rotation_from_euler(e) * skew(omega);
  EXPECT_NEAR((r_dot_numeric - r_dot).norm(), 0.0, 1e-5);
}

TEST(Kinematics, WrapAngle) {
  EXPECT_NEAR(wrap_angle_rad(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle_rad(-3 * std::numbers::pi / 2), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle_rad(0.5), 0.5, 1e-12);
  EXPECT_NEAR(wrap_angle_rad(-std::numbers::pi), std::numbers::pi, 1e-12);
}

}  // namespace
}  // namespace lauv::sim
