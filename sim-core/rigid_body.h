// One vehicle's rigid body at its CG in a PhysicsWorld, with its hull capsule for contacts.
// World-frame quantities throughout; the conversion to the paper's CB body frame lives in
// VehicleSimulation.
#pragma once

#include <ode/ode.h>

#include "kinematics.h"
#include "physics_world.h"

namespace lauv::sim {

struct RigidBodySetup {
  double mass_kg = 18.0;
  Matrix3 inertia_at_cg_kgm2 = Matrix3::Identity();
  // Collision capsule along body x, centred at this CG offset.
  double hull_radius_m = 0.075;
  double hull_length_m = 1.08;
  Vector3 hull_centre_from_cg_m = Vector3::Zero();
};

class RigidBody {
 public:
  RigidBody(PhysicsWorld& world, const RigidBodySetup& setup);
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
  int index() const { return index_; }  // in the world's contacts

  // Force at the CG and torque (world frame) for the world's next step.
  void add_force_and_torque(const Vector3& force_ned_N, const Vector3& torque_ned_Nm);

 private:
  dBodyID body_ = nullptr;  // owned by the world
  dGeomID hull_ = nullptr;
  int index_ = 0;
  double mass_kg_;
  Matrix3 inertia_at_cg_;
};

}  // namespace lauv::sim
