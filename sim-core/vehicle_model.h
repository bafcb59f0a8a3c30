// The right-hand side of the paper's model as one pure function of (state, actuation):
// what trim, linearisation, the ODE stepping and the tests all call.
#pragma once

#include <vector>

#include "actuation.h"
#include "hydrodynamics.h"
#include "vehicle_params.h"

namespace lauv::sim {

struct ModelInputs {
  Vector6 nu = Vector6::Zero();  // [u v w p q r] relative to the water, at the CB, body frame
  double depth_m = 0.0;          // CB depth, for the surface
  Matrix3 body_to_earth = Matrix3::Identity();
  std::vector<double> fin_angles_rad;
  double thrust_N = 0.0;
  // Any other force and moment on the hull at the CB, body frame (a leak's added weight).
  Vector6 external_tau = Vector6::Zero();
};

struct ModelOutput {
  Vector6 nu_dot;               // body-frame acceleration solved with the full M
  Vector6 total_force;          // tau - C nu - D nu - L nu - g, at the CB
  double submerged_fraction = 1.0;
};

class VehicleModel {
 public:
  VehicleModel(const VehicleParams& params, const EnvironmentParams& env);

  ModelOutput evaluate(const ModelInputs& in) const;
  Vector6 total_force(const ModelInputs& in, double* submerged_fraction = nullptr) const;

  const VehicleParams& params() const { return params_; }
  const EnvironmentParams& environment() const { return env_; }
  const Hydrodynamics& hydrodynamics() const { return hydro_; }
  const std::vector<FinGeometry>& fins() const { return fins_; }

 private:
  VehicleParams params_;
  EnvironmentParams env_;
  Hydrodynamics hydro_;
  std::vector<FinGeometry> fins_;
};

}  // namespace lauv::sim
