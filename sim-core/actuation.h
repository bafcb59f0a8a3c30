// tau of the paper: propeller thrust with its reaction roll moment, and the lift of each
// control fin applied at that fin's own position (so differential deflections roll).
#pragma once

#include <vector>

#include "kinematics.h"
#include "vehicle_params.h"

namespace lauv::sim {

// Per-fin geometry derived from the params, in the body frame at the CB.
struct FinGeometry {
  Vector3 position_m;        // centre of pressure
  Vector3 lift_direction;    // unit force direction for a positive deflection
};

std::vector<FinGeometry> fin_geometry(const TailParams& tail);

// Thrust [N] for a shaft speed [RPM] through the configured thrust curve.
double propeller_thrust_N(const PropellerParams& prop, double shaft_rpm);

// Generalized force at the CB from the propeller.
Vector6 propeller_force(const PropellerParams& prop, double thrust_N);

// Generalized force at the CB from all fins; fin_angles_rad has one entry per fin.
// u_m_s is the surge speed through the water (lift goes with u|u|).
Vector6 fin_force(const TailParams& tail, const std::vector<FinGeometry>& geometry,
                  const std::vector<double>& fin_angles_rad, double u_m_s);

// Maps the paper's pair deflections (delta_s: dive, delta_r: rudder) and a roll command onto
// the individual fins by the least-squares inverse of the tail's effectiveness, so that the
// 4-fin cross tail gives fin = delta_s (+-delta_roll) for the horizontal pair, as the paper
// and DUNE's allocator do, and any other tail (3-fin) gives the same pitch/yaw effect.
class FinMixer {
 public:
  explicit FinMixer(const TailParams& tail);
  std::vector<double> mix(double delta_s_rad, double delta_r_rad, double delta_roll_rad) const;

 private:
  Eigen::MatrixXd pseudo_inverse_;  // fins x 3
  double radius_m_;
};

}  // namespace lauv::sim
