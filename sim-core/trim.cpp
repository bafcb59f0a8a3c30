#include "trim.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

namespace lauv::sim {

namespace {
VehicleParams without_roll_moment(VehicleParams p) {
  p.propeller.roll_moment_enabled = false;
  return p;
}
EnvironmentParams deep_water(EnvironmentParams env) {
  env.surface_enabled = false;
  return env;
}

using Residual = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

// Damped Newton with a numerical Jacobian; returns the root or nothing.
std::optional<Eigen::Vector3d> newton(const Residual& f, Eigen::Vector3d x, const Eigen::Vector3d& scale) {
  constexpr int kMaxIterations = 100;
  constexpr double kTolerance = 1e-11;
  Eigen::Vector3d fx = f(x);
  for (int it = 0; it < kMaxIterations; ++it) {
    if (!fx.allFinite()) return std::nullopt;
    if (fx.norm() < kTolerance) return x;
    Eigen::Matrix3d jac;
    for (int j = 0; j < 3; ++j) {
      const double h = 1e-7 * scale(j);
      Eigen::Vector3d xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      jac.col(j) = (f(xp) - f(xm)) / (2 * h);
    }
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(jac);
    if (!lu.isInvertible()) return std::nullopt;
    const Eigen::Vector3d dx = lu.solve(-fx);
    double alpha = 1.0;
    bool improved = false;
    for (int ls = 0; ls < 30; ++ls, alpha *= 0.5) {
      const Eigen::Vector3d trial = x + alpha * dx;
      const Eigen::Vector3d ft = f(trial);
      if (ft.allFinite() && ft.norm() < fx.norm()) {
        x = trial;
        fx = ft;
        improved = true;
        break;
      }
    }
    if (!improved) return fx.norm() < 1e-8 ? std::optional(x) : std::nullopt;
  }
  return fx.norm() < 1e-8 ? std::optional(x) : std::nullopt;
}

bool pole_less(const std::complex<double>& a, const std::complex<double>& b) {
  if (a.real() != b.real()) return a.real() > b.real();
  return a.imag() > b.imag();
}
}  // namespace

TrimSolver::TrimSolver(const VehicleParams& params, const EnvironmentParams& env)
    : model_(without_roll_moment(params), deep_water(env)), mixer_(params.tail) {}

ModelInputs TrimSolver::vertical_plane_inputs(double u, double w, double q, double theta, double delta_s,
                                              double x_prop) const {
  ModelInputs in;
  in.nu << u, 0.0, w, 0.0, q, 0.0;
  in.depth_m = 100.0;
  in.body_to_earth = rotation_from_euler({0.0, theta, 0.0});
  in.fin_angles_rad = mixer_.mix(delta_s, 0.0, 0.0);
  in.thrust_N = x_prop;
  return in;
}

Eigen::Vector3d TrimSolver::residual(double u, double w, double theta, double delta_s, double x_prop) const {
  const Vector6 f = model_.total_force(vertical_plane_inputs(u, w, 0.0, theta, delta_s, x_prop));
  return {f(0), f(2), f(4)};
}

std::vector<std::complex<double>> TrimSolver::poles(double u, double w, double theta, double delta_s,
                                                    double x_prop) const {
  const Matrix6& m = model_.hydrodynamics().mass_matrix();
  Eigen::Matrix2d m_wq;
  m_wq << m(2, 2), m(2, 4), m(4, 2), m(4, 4);
  const Eigen::Matrix2d m_wq_inv = m_wq.inverse();
  // x = (w, q, theta): [w_dot, q_dot] from the heave and pitch rows with u_dot = 0; theta_dot = q.
  auto dynamics = [&](const Eigen::Vector3d& x) {
    const Vector6 f = model_.total_force(vertical_plane_inputs(u, x(0), x(1), x(2), delta_s, x_prop));
    const Eigen::Vector2d acc = m_wq_inv * Eigen::Vector2d(f(2), f(4));
    return Eigen::Vector3d(acc(0), acc(1), x(1));
  };
  const Eigen::Vector3d x0(w, 0.0, theta);
  Eigen::Matrix3d a;
  for (int j = 0; j < 3; ++j) {
    constexpr double h = 1e-6;
    Eigen::Vector3d xp = x0, xm = x0;
    xp(j) += h;
    xm(j) -= h;
    a.col(j) = (dynamics(xp) - dynamics(xm)) / (2 * h);
  }
  const Eigen::EigenSolver<Eigen::Matrix3d> eig(a);
  std::vector<std::complex<double>> out(eig.eigenvalues().data(), eig.eigenvalues().data() + 3);
  std::sort(out.begin(), out.end(), pole_less);
  return out;
}

TrimPoint TrimSolver::make_point(double u, double w, double theta, double delta_s, double x_prop) const {
  TrimPoint p;
  p.delta_s_rad = delta_s;
  p.z_G_m = model_.params().rigid_body.z_G_m;
  p.x_prop_N = x_prop;
  p.u_m_s = u;
  p.w_m_s = w;
  p.theta_rad = theta;
  p.zdot_m_s = -std::sin(theta) * u + std::cos(theta) * w;
  p.poles = poles(u, w, theta, delta_s, x_prop);
  return p;
}

TrimOutcome TrimSolver::solve_for_delta_s(double delta_s, double u) const {
  const Residual f = [&](const Eigen::Vector3d& x) { return residual(u, x(0), x(1), delta_s, x(2)); };
  const double drag_N = -model_.params().linear_damping.X_u * u - model_.params().quadratic_damping.X_uu * u * std::abs(u);
  // Several starting pitches: near-vertical equilibria are far from level flight. Of the
  // equilibria found, the one closest to level is the one a dive from level flight reaches.
  std::optional<Eigen::Vector3d> best;
  for (double theta0_deg = 0.0; theta0_deg <= 85.0; theta0_deg += 5.0) {
    for (double sign : {-1.0, 1.0}) {
      const Eigen::Vector3d x0(0.0, sign * theta0_deg * std::numbers::pi / 180.0, drag_N);
      const auto root = newton(f, x0, Eigen::Vector3d(0.01, 0.01, 1.0));
      if (!root || std::abs((*root)(1)) >= std::numbers::pi / 2) continue;
      if (!best || std::abs((*root)(1)) < std::abs((*best)(1))) best = root;
    }
    if (best) break;
  }
  if (!best) {
    return {std::nullopt, "no vertical-plane equilibrium with |theta| < 90 deg at this delta_s: the fin moment "
                          "exceeds what the restoring moment z_G W can balance"};
  }
  return {make_point(u, (*best)(0), (*best)(1), delta_s, (*best)(2)), {}};
}

TrimOutcome TrimSolver::solve_for_theta(double theta, double u) const {
  if (std::abs(theta) >= std::numbers::pi / 2) return {std::nullopt, "theta must be within (-90, 90) deg"};
  const Residual f = [&](const Eigen::Vector3d& x) { return residual(u, x(0), theta, x(1), x(2)); };
  const double drag_N = -model_.params().linear_damping.X_u * u - model_.params().quadratic_damping.X_uu * u * std::abs(u);
  const auto root = newton(f, Eigen::Vector3d(0.0, 0.0, drag_N), Eigen::Vector3d(0.01, 0.01, 1.0));
  if (!root) return {std::nullopt, "no fin angle holds this pitch in steady flight"};
  return {make_point(u, (*root)(0), theta, (*root)(1), (*root)(2)), {}};
}

}  // namespace lauv::sim
