// Several vehicles in one ODE world (the paper's MVS): each its own model, actuators and
// body; one collision space, one seabed, one step for all. A step is two halves so the
// caller can give each vehicle its set-points as they arrived: begin_vehicle_step for each
// vehicle, then finish_step (ODE with the contacts, every vehicle read back).
// Pure like the rest of sim-core: time is a number.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "physics_world.h"
#include "vehicle_simulation.h"

namespace lauv::sim {

class WorldSimulation {
 public:
  // The world's seabed (and so its contacts) come from this environment.
  WorldSimulation(const EnvironmentParams& environment, double step_s);

  // Returns the vehicle's index. Throws std::invalid_argument for a non-finite initial state.
  int add_vehicle(const VehicleParams& params, const EnvironmentParams& environment, const InitialCondition& initial);
  std::size_t size() const { return vehicles_.size(); }
  VehicleSimulation& vehicle(std::size_t i) { return *vehicles_.at(i); }
  const VehicleSimulation& vehicle(std::size_t i) const { return *vehicles_.at(i); }
  double step_s() const { return step_s_; }

  // Throws DivergedError (naming nothing but the vehicle's step; the caller knows which).
  void begin_vehicle_step(std::size_t i, const StepInputs& inputs);
  // Every vehicle must have begun (std::logic_error otherwise). Returns this step's contacts
  // (body indices are vehicle indices).
  const std::vector<WorldContact>& finish_step();
  // The whole step with constant set-points per vehicle, each in its water of the step before,
  // healthy and dry (tests, benchmarks).
  const std::vector<WorldContact>& step(std::span<const ActuatorSetpoints> setpoints);

 private:
  double step_s_;
  PhysicsWorld physics_;
  std::vector<std::unique_ptr<VehicleSimulation>> vehicles_;
  std::vector<bool> begun_;
};

}  // namespace lauv::sim
