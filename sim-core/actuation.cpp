#include "actuation.h"

#include <cmath>

namespace lauv::sim {

std::vector<FinGeometry> fin_geometry(const TailParams& tail) {
  std::vector<FinGeometry> out;
  out.reserve(tail.fins.size());
  for (const auto& fin : tail.fins) {
    const Vector3 radial(0.0, std::cos(fin.position_angle_rad), std::sin(fin.position_angle_rad));
    const Vector3 tangential = Vector3::UnitX().cross(radial);
    out.push_back({Vector3(tail.x_m, 0.0, 0.0) + tail.radius_m * radial, fin.lift_sign * tangential});
  }
  return out;
}

double propeller_thrust_N(const PropellerParams& prop, double shaft_rpm) {
  return prop.thrust_k2_N_per_rpm2 * shaft_rpm * std::abs(shaft_rpm) + prop.thrust_k1_N_per_rpm * shaft_rpm;
}

Vector6 propeller_force(const PropellerParams& prop, double thrust_N) {
  Vector6 tau = Vector6::Zero();
  tau(0) = thrust_N;
  if (prop.roll_moment_enabled) tau(3) = prop.roll_moment_per_thrust_m * thrust_N;
  return tau;
}

Vector6 fin_force(const TailParams& tail, const std::vector<FinGeometry>& geometry,
                  const std::vector<double>& fin_angles_rad, double u_m_s) {
  Vector3 force = Vector3::Zero();
  Vector3 moment = Vector3::Zero();
  const double dynamic = tail.lift_N_per_rad_per_u2 * u_m_s * std::abs(u_m_s);
  const size_t n = std::min(geometry.size(), fin_angles_rad.size());
  for (size_t i = 0; i < n; ++i) {
    const Vector3 f = dynamic * fin_angles_rad[i] * geometry[i].lift_direction;
    force += f;
    moment += geometry[i].position_m.cross(f);
  }
  Vector6 tau;
  tau << force, moment;
  return tau;
}

FinMixer::FinMixer(const TailParams& tail) : radius_m_(tail.radius_m) {
  const auto geometry = fin_geometry(tail);
  // Rows: heave force, sway force, roll moment (about x, per unit radius) per unit deflection.
  Eigen::MatrixXd effect(3, static_cast<Eigen::Index>(geometry.size()));
  for (size_t i = 0; i < geometry.size(); ++i) {
    const auto col = static_cast<Eigen::Index>(i);
    effect(0, col) = geometry[i].lift_direction.z();
    effect(1, col) = geometry[i].lift_direction.y();
    effect(2, col) = geometry[i].position_m.cross(geometry[i].lift_direction).x() / radius_m_;
  }
  pseudo_inverse_ = effect.completeOrthogonalDecomposition().pseudoInverse();
}

std::vector<double> FinMixer::mix(double delta_s_rad, double delta_r_rad, double delta_roll_rad) const {
  // What a pair of cross-tail fins would produce: Z = -2 delta_s, Y = +2 delta_r (per unit
  // fin lift), and four fins each rolling by delta_roll.
  Eigen::Vector3d wanted(-2.0 * delta_s_rad, 2.0 * delta_r_rad, 4.0 * delta_roll_rad);
  const Eigen::VectorXd fins = pseudo_inverse_ * wanted;
  return {fins.data(), fins.data() + fins.size()};
}

}  // namespace lauv::sim
