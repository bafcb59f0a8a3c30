#include "kinematics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace lauv::sim {

Matrix3 skew(const Vector3& a) {
  Matrix3 s;
  s << 0.0, -a.z(), a.y(),  //
      a.z(), 0.0, -a.x(),   //
      -a.y(), a.x(), 0.0;
  return s;
}

Matrix3 rotation_from_euler(const EulerAngles& e) {
  const double cphi = std::cos(e.phi_rad), sphi = std::sin(e.phi_rad);
  const double cth = std::cos(e.theta_rad), sth = std::sin(e.theta_rad);
  const double cpsi = std::cos(e.psi_rad), spsi = std::sin(e.psi_rad);
  Matrix3 r;
  r << cpsi * cth, cpsi * sth * sphi - spsi * cphi, spsi * sphi + cpsi * cphi * sth,  //
      spsi * cth, cpsi * cphi + sphi * sth * spsi, sth * spsi * cphi - cpsi * sphi,   //
      -sth, cth * sphi, cth * cphi;
  return r;
}

EulerAngles euler_from_rotation(const Matrix3& r) {
  EulerAngles e;
  e.phi_rad = std::atan2(r(2, 1), r(2, 2));
  e.theta_rad = -std::asin(std::clamp(r(2, 0), -1.0, 1.0));
  e.psi_rad = std::atan2(r(1, 0), r(0, 0));
  return e;
}

Matrix3 euler_rate_matrix(const EulerAngles& e) {
  const double cphi = std::cos(e.phi_rad), sphi = std::sin(e.phi_rad);
  const double cth = std::cos(e.theta_rad), tth = std::tan(e.theta_rad);
  Matrix3 j2;
  j2 << 1.0, sphi * tth, cphi * tth,  //
      0.0, cphi, -sphi,               //
      0.0, sphi / cth, cphi / cth;
  return j2;
}

double wrap_angle_rad(double angle_rad) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  double wrapped = std::fmod(angle_rad + std::numbers::pi, two_pi);
  if (wrapped <= 0.0) wrapped += two_pi;
  return wrapped - std::numbers::pi;
}

}  // namespace lauv::sim
