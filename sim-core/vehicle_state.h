// The truth the simulation publishes after every step (the MuJoCo "data" half).
#pragma once

#include "kinematics.h"

namespace lauv::sim {

struct VehicleState {
  double time_s = 0.0;                       // virtual time of this state
  Vector3 position_ned_m = Vector3::Zero();  // CB; z is the depth
  EulerAngles euler;
  Matrix3 body_to_earth = Matrix3::Identity();
  Vector6 nu = Vector6::Zero();       // [u v w p q r] relative to the water, at the CB
  Vector6 nu_dot = Vector6::Zero();   // body-frame acceleration of this step: the model's, plus a contact's
  Vector3 velocity_over_ground_ned_m_s = Vector3::Zero();  // CB
  double thrust_N = 0.0;
  double submerged_fraction = 1.0;
  bool seabed_contact = false;   // the hull touched the seabed in this step
  bool vehicle_contact = false;  // the hull touched another vehicle's in this step

  double depth_m() const { return position_ned_m.z(); }
  double surge_m_s() const { return nu(0); }
};

// Where a run starts: the CB's pose and its velocity relative to the water.
struct InitialCondition {
  Vector3 position_ned_m = Vector3::Zero();
  EulerAngles euler;
  Vector6 nu = Vector6::Zero();
};

}  // namespace lauv::sim
