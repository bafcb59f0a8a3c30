#include "world_simulation.h"

#include <stdexcept>

namespace lauv::sim {

WorldSimulation::WorldSimulation(const EnvironmentParams& environment, double step_s)
    : step_s_(step_s), physics_(PhysicsWorldSetup{environment.seabed_enabled, environment.seabed_depth_m}) {}

int WorldSimulation::add_vehicle(const VehicleParams& params, const EnvironmentParams& environment,
                                 const InitialCondition& initial) {
  auto vehicle = std::make_unique<VehicleSimulation>(params, environment, step_s_, physics_);
  vehicle->reset(initial);
  vehicles_.push_back(std::move(vehicle));
  begun_.push_back(false);
  return static_cast<int>(vehicles_.size() - 1);
}

void WorldSimulation::begin_vehicle_step(std::size_t i, const StepInputs& inputs) {
  if (begun_.at(i)) throw std::logic_error("a vehicle began its step twice");
  vehicles_[i]->begin_step(inputs);
  begun_[i] = true;
}

const std::vector<WorldContact>& WorldSimulation::finish_step() {
  for (bool begun : begun_)
    if (!begun) throw std::logic_error("the world stepped before every vehicle began its step");
  const auto& contacts = physics_.step(step_s_);
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    begun_[i] = false;
    vehicles_[i]->end_step(physics_);
  }
  return contacts;
}

const std::vector<WorldContact>& WorldSimulation::step(std::span<const ActuatorSetpoints> setpoints) {
  if (setpoints.size() != vehicles_.size()) throw std::invalid_argument("one set of set-points per vehicle");
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    StepInputs inputs;
    inputs.at_start = setpoints[i];
    inputs.current_ned_m_s = vehicles_[i]->current_ned();
    begin_vehicle_step(i, inputs);
  }
  return finish_step();
}

}  // namespace lauv::sim
