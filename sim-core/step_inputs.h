// What one physics step takes besides the vehicle's own state (MuJoCo's split: the model is
// fixed, the data moves, and the inputs are handed to each step): the commands with their
// arrival times, the water it moves in, and what failures do to its actuators and hull.
// Nothing sets these on the simulation between steps; the caller (the bridge: the twins'
// set-points, the environment, the fault engine) composes them every step.
#pragma once

#include <span>

#include "actuator_dynamics.h"
#include "kinematics.h"

namespace lauv::sim {

struct StepInputs {
  ActuatorSetpoints at_start;               // what holds from the step's start
  std::span<const TimedSetpoints> changes;  // each from its time on, in [start, start + step), ascending
  Vector3 current_ned_m_s = Vector3::Zero();  // constant water current in NED (velocities are relative to it)
  ActuatorFaults actuator_faults;           // healthy by default
  // Water in the hull: weight at a point of the hull, from the CB in the body frame (not
  // mass or inertia: the water sloshes with the hull only approximately, and the weight is
  // what dominates).
  double leak_weight_N = 0.0;
  Vector3 leak_position_from_cb_m = Vector3::Zero();
};

}  // namespace lauv::sim
