#include "fault_physics.h"

#include <algorithm>

#include "vehicle_simulation.h"

namespace lauv::bridge {

double FaultPhysicsPort::fin_angle_rad(std::size_t fin) const {
  const auto& fins = simulation_.actuators().fin_angles_rad;
  return fin < fins.size() ? fins[fin] : 0.0;
}

sim::Vector3 FaultPhysicsPort::current_ned_m_s() const { return simulation_.current_ned(); }

void FaultPhysicsPort::set_current_ned_m_s(const sim::Vector3& current) { simulation_.set_current_ned(current); }

void FaultPhysicsPort::apply(const PhysicsFaultInputs& inputs) {
  simulation_.set_actuator_faults(inputs.actuators);
  simulation_.set_leak(std::min(inputs.leak_N, kMaxLeakWeight_N), inputs.leak_at_m);
}

}  // namespace lauv::bridge
