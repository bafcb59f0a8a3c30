// The ODE side: one rigid body at the vehicle's CG in an NED world without gravity (weight
// and buoyancy come from the model), and an optional flat seabed with contact.
// World-frame quantities throughout; the conversion to the paper's CB body frame lives in
// VehicleSimulation.
#pragma once

#include <ode/ode.h>

#include "kinematics.h"

namespace lauv::sim {

struct RigidBodySetup {
  double mass_kg = 18.0;
  Matrix3 inertia_at_cg_kgm2 = Matrix3::Identity();
  bool seabed_enabled = false;
  double seabed_depth_m = 50.0;
  // Collision capsule along body x (only used with the seabed), centred at this CG offset.
  double hull_radius_m = 0.075;
  double hull_length_m = 1.08;
  Vector3 hull_centre_from_cg_m = Vector3::Zero();
};

class RigidBody {
 public:
  explicit RigidBody(const RigidBodySetup& setup);
  ~RigidBody();
  RigidBody(const RigidBody&) = delete;
  RigidBody& operator=(const RigidBody&) = delete;

  void set_pose(const Vector3& cg_position_ned_m, const Matrix3& body_to_earth);
  void set_velocity(const Vector3& cg_velocity_ned_m_s, const Vector3& angular_velocity_ned_rad_s);

  Vector3 position() const;
  Matrix3 rotation() const;
  Vector3 linear_velocity() const;
  Vector3 angular_velocity() const;
  const Matrix3& inertia_at_cg() const { return inertia_at_cg_; }
  double mass_kg() const { return mass_kg_; }

  // Applies the force at the CG and the torque (world frame), resolves seabed contact and
  // advances one fixed step. Returns whether the hull touched the seabed.
  bool step(const Vector3& force_ned_N, const Vector3& torque_ned_Nm, double dt_s);

 private:
  dWorldID world_ = nullptr;
  dBodyID body_ = nullptr;
  dSpaceID space_ = nullptr;
  dGeomID seabed_ = nullptr;
  dGeomID hull_ = nullptr;
  dJointGroupID contacts_ = nullptr;
  double mass_kg_;
  Matrix3 inertia_at_cg_;
};

}  // namespace lauv::sim
