// The ODE side of a world: one dWorld without gravity (weight and buoyancy come from the
// model), one collision space (a hash space: broad phase linear in the number of hulls), an
// optional flat seabed, and the contacts of each step. Each vehicle is a RigidBody in it; a
// world of one is what a single-vehicle run uses.
#pragma once

#include <ode/ode.h>

#include <cstdint>
#include <string>
#include <vector>

#include "kinematics.h"

namespace lauv::sim {

struct PhysicsWorldSetup {
  bool seabed_enabled = false;
  double seabed_depth_m = 50.0;
};

// One touching pair after a step: two hulls (by body index) or a hull and the seabed.
struct WorldContact {
  static constexpr int kSeabed = -1;
  int body_a = 0;
  int body_b = kSeabed;
  Vector3 position_ned_m = Vector3::Zero();  // the deepest contact point
  double penetration_m = 0.0;
};

// What ODE would print on stderr (dMessage: its LCP solver's "internal error" when many
// contacts pile up, e.g. hulls started at one point), kept instead for the caller to report.
// Process-wide, as ODE's message handler is.
struct SolverMessages {
  std::uint64_t count = 0;         // since the last take
  std::vector<std::string> texts;  // the first few of them, "ODE message N: ..."
};
SolverMessages take_solver_messages();

class PhysicsWorld {
 public:
  explicit PhysicsWorld(const PhysicsWorldSetup& setup);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // A body and its hull capsule (along body x, centred at an offset from the body's origin).
  // Returns the body's index (0, 1, ... in order of creation).
  int add_body(dBodyID* body, dGeomID* hull, double radius_m, double length_m, const Vector3& hull_centre_m);
  dWorldID ode_world() const { return world_; }

  // Collides every hull with the seabed and with each other, advances one step with the
  // contacts as joints, and returns the contacts of this step (body_a < body_b for pairs).
  const std::vector<WorldContact>& step(double dt_s);
  const std::vector<WorldContact>& contacts() const { return contacts_; }
  bool touched(int body) const;  // in this step's contacts

 private:
  static void near_callback(void* self, dGeomID a, dGeomID b);
  void collide_pair(dGeomID a, dGeomID b);

  dWorldID world_ = nullptr;
  dSpaceID space_ = nullptr;
  dGeomID seabed_ = nullptr;
  dJointGroupID contact_joints_ = nullptr;
  std::vector<dBodyID> bodies_;
  std::vector<WorldContact> contacts_;
};

}  // namespace lauv::sim
