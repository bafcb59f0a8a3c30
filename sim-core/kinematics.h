// Frames and attitude: NED earth frame, SNAME body frame (x forward, y starboard, z down),
// ZYX Euler angles (phi, theta, psi). Pure math, no state.
#pragma once

#include <Eigen/Dense>

namespace lauv::sim {

using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct EulerAngles {
  double phi_rad = 0.0;    // roll
  double theta_rad = 0.0;  // pitch, positive nose up
  double psi_rad = 0.0;    // yaw (heading), positive clockwise seen from above
};

// S(a) with S(a) b = a x b.
Matrix3 skew(const Vector3& a);

// Body-to-earth rotation J1(eta2) = Rz(psi) Ry(theta) Rx(phi).
Matrix3 rotation_from_euler(const EulerAngles& euler);
EulerAngles euler_from_rotation(const Matrix3& body_to_earth);

// J2(eta2): Euler angle rates from body angular rates [p q r]. Singular at theta = +-90 deg.
Matrix3 euler_rate_matrix(const EulerAngles& euler);

// Wraps an angle to (-pi, pi].
double wrap_angle_rad(double angle_rad);

}  // namespace lauv::sim
