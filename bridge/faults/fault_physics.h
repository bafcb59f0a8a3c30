// The one place the faults touch the simulation: the physics kinds add up their inputs
// here, and FaultPhysicsPort hands them to sim-core through its setters (the calls to turn
// into per-step inputs when the step takes them).
#pragma once

#include <cstddef>

#include "actuator_dynamics.h"
#include "kinematics.h"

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
  double leak_N = 0.0;
  sim::Vector3 leak_at_m = sim::Vector3::Zero();
};

class FaultPhysicsPort {
 public:
  explicit FaultPhysicsPort(sim::VehicleSimulation& simulation) : simulation_(simulation) {}
  double fin_angle_rad(std::size_t fin) const;  // 0 when there is no such fin
  sim::Vector3 current_ned_m_s() const;
  void set_current_ned_m_s(const sim::Vector3& current);
  // Several leaks at once add up, to no more than one hull full of water.
  void apply(const PhysicsFaultInputs& inputs);

 private:
  sim::VehicleSimulation& simulation_;
};

}  // namespace lauv::bridge
