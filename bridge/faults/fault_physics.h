// Where the faults meet the physics: the physics kinds add up their effect in one step as
// inputs (PhysicsFaultInputs), which become part of that step's sim::StepInputs; the faults
// never set anything on the simulation. FaultPhysicsPort is what a kind may read of it (a
// fin sticks where it is).
#pragma once

#include <cstddef>
#include <optional>
#include <span>

#include "actuator_dynamics.h"
#include "kinematics.h"
#include "step_inputs.h"

namespace lauv::sim {
class VehicleSimulation;
}

namespace lauv::bridge {

// What the physics can take from a fault (scenario files, `ctl add-fault` and `ctl set` alike).
inline constexpr double kMaxWaterCurrent_m_s = 5.0;  // |current_ned_m_s|
inline constexpr double kMaxLeakRate_N_s = 100.0;
inline constexpr double kMaxLeakWeight_N = 500.0;     // max_N: ~3x the LAUV's weight, a hull full of water
inline constexpr double kMaxLeakOffset_m = 2.0;       // each coordinate of position_m, from the CB

// The physics kinds' effect in one step, added up over the active faults.
struct PhysicsFaultInputs {
  sim::ActuatorFaults actuators;
  double leak_N = 0.0;  // several leaks add up, to no more than one hull full of water
  sim::Vector3 leak_at_m = sim::Vector3::Zero();
  std::optional<sim::Vector3> current_ned_m_s;  // a current fault's water (none: the environment's)
};

// One step's inputs: the set-points, the water (a fault's current, else the environment's)
// and what the faults do to the actuators and the hull.
sim::StepInputs step_inputs(const PhysicsFaultInputs& faults, const sim::Vector3& water_current_ned_m_s,
                            const sim::ActuatorSetpoints& at_start, std::span<const sim::TimedSetpoints> changes);

class FaultPhysicsPort {
 public:
  explicit FaultPhysicsPort(const sim::VehicleSimulation& simulation) : simulation_(simulation) {}
  double fin_angle_rad(std::size_t fin) const;  // 0 when there is no such fin

 private:
  const sim::VehicleSimulation& simulation_;
};

}  // namespace lauv::bridge
