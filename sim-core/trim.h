// Vertical-plane equilibrium of the full model, the way the paper made its Tables I and II:
// q = 0, no roll, propeller roll moment off, surge held; X_prop is solved with w and theta.
// Poles: eigenvalues of the linearisation in (w, q, theta) with u held (surge row dropped).
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "vehicle_model.h"

namespace lauv::sim {

struct TrimPoint {
  double delta_s_rad = 0.0;
  double z_G_m = 0.0;
  double x_prop_N = 0.0;
  double u_m_s = 0.0;
  double w_m_s = 0.0;
  double theta_rad = 0.0;
  double zdot_m_s = 0.0;
  std::vector<std::complex<double>> poles;  // sorted by real part, slowest first
};

struct TrimOutcome {
  std::optional<TrimPoint> point;
  std::string failure;  // why there is no equilibrium, when point is empty
};

class TrimSolver {
 public:
  // The params' propeller roll moment is switched off and the surface ignored here.
  TrimSolver(const VehicleParams& params, const EnvironmentParams& env);

  // Forward trim: given delta_s, solve w, theta, X_prop.
  TrimOutcome solve_for_delta_s(double delta_s_rad, double u_m_s) const;
  // Inverse trim: given theta, solve w, delta_s, X_prop (for the near-vertical rows).
  TrimOutcome solve_for_theta(double theta_rad, double u_m_s) const;

  // The vertical-plane residual [X, Z, M] at (u, w, theta, delta_s, X_prop), q = 0.
  Eigen::Vector3d residual(double u, double w, double theta, double delta_s, double x_prop) const;
  // Poles of the (w, q, theta) linearisation at an equilibrium.
  std::vector<std::complex<double>> poles(double u, double w, double theta, double delta_s, double x_prop) const;

 private:
  ModelInputs vertical_plane_inputs(double u, double w, double q, double theta, double delta_s, double x_prop) const;
  TrimPoint make_point(double u, double w, double theta, double delta_s, double x_prop) const;

  VehicleModel model_;
  FinMixer mixer_;
};

}  // namespace lauv::sim
