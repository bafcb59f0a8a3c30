// One vehicle stepped at a fixed step on ODE so that its rigid body follows the paper's
// model exactly: each step the model's acceleration (solved with the full M at the CB) is
// turned into the force and torque that give the ODE body at the CG the same motion.
// Alone it owns a world of one; in a WorldSimulation it is one body of a shared world,
// stepped in two halves (begin_step for every vehicle, the world's step, end_step).
// No clock here: time is a number that advances by the step.
#pragma once

#include <memory>
#include <span>

#include "actuator_dynamics.h"
#include "divergence.h"
#include "rigid_body.h"
#include "step_inputs.h"
#include "vehicle_model.h"
#include "vehicle_state.h"

namespace lauv::sim {

class VehicleSimulation {
 public:
  VehicleSimulation(const VehicleParams& params, const EnvironmentParams& env, double step_s = 0.01);
  // A body of a shared world (the world outlives the simulation).
  VehicleSimulation(const VehicleParams& params, const EnvironmentParams& env, double step_s, PhysicsWorld& world);
  ~VehicleSimulation();

  // Throws std::invalid_argument for a non-finite initial condition.
  void reset(const InitialCondition& initial);
  // One step with its inputs (step_inputs.h). Throws DivergedError (step number and state in
  // the message) instead of giving ODE a non-finite or runaway step; the state is then the
  // last good one. Set-point changes are applied piecewise (the actuator dynamics integrate
  // the old set-point up to a change's time), so a command acts from the instant it arrived;
  // a change at or after the step's end is the caller's error: std::invalid_argument.
  const VehicleState& step(const StepInputs& inputs);
  // The same with only set-points: in the water of the step before, healthy, dry (tests,
  // benchmarks, the on-board models' closed loops).
  const VehicleState& step(const ActuatorSetpoints& setpoints);
  const VehicleState& step(const ActuatorSetpoints& at_start, std::span<const TimedSetpoints> changes);
  // The two halves of a step in a shared world: begin_step integrates the actuators, runs
  // the model and hands the force to the body (throws DivergedError as step does); after the
  // world's step, end_step reads the body back. A contact's impulse shows in nu_dot (what
  // the accelerometers feel) for the steps the body touched.
  void begin_step(const StepInputs& inputs);
  const VehicleState& end_step(const PhysicsWorld& world);
  int body_index() const;

  // The water current of the last step (the environment's before the first). A new current
  // keeps the motion over ground continuous; only the water moves differently from then on.
  const Vector3& current_ned() const { return current_ned_m_s_; }

  const VehicleState& state() const { return state_; }
  const ActuatorState& actuators() const { return actuators_; }
  const VehicleModel& model() const { return model_; }
  double step_s() const { return step_s_; }

  // CB <-> CG conversion used every step; public so the tests can check it is exact.
  struct CgMotion {
    Vector3 position_ned_m;
    Vector3 velocity_ned_m_s;  // over ground
    Vector3 angular_velocity_ned_rad_s;
  };
  CgMotion cg_motion_from(const Vector3& cb_position_ned_m, const Matrix3& body_to_earth, const Vector6& nu) const;
  // Body-frame nu (relative to the water) and CB position from the CG's world motion.
  void cb_motion_from(const CgMotion& cg, const Matrix3& body_to_earth, Vector3& cb_position_ned_m, Vector6& nu) const;

 private:
  void read_state_from_body();
  [[noreturn]] void diverged(const std::string& what, const ModelInputs& in, const Vector6& nu_dot) const;

  VehicleModel model_;
  ActuatorDynamics actuator_dynamics_;
  double step_s_;
  Vector3 r_g_m_;  // CG relative to the CB, body frame
  Vector3 current_ned_m_s_;
  std::unique_ptr<PhysicsWorld> own_world_;  // alone: a world of one
  std::unique_ptr<RigidBody> body_;
  // What begin_step handed to ODE, for end_step: the body's velocities without a contact.
  ModelInputs pending_in_;
  Vector6 pending_nu_dot_ = Vector6::Zero();
  Vector3 expected_cg_velocity_ned_ = Vector3::Zero();
  Vector3 expected_angular_velocity_ned_ = Vector3::Zero();
  double pending_submerged_fraction_ = 1.0;
  bool step_begun_ = false;
  VehicleState state_;
  ActuatorState actuators_;
  long long step_count_ = 0;
};

}  // namespace lauv::sim
