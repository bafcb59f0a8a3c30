#include "fault_physics.h"

#include "vehicle_simulation.h"

namespace lauv::bridge {

double FaultPhysicsPort::fin_angle_rad(std::size_t fin) const {
  const auto& fins = simulation_.actuators().fin_angles_rad;
  return fin < fins.size() ? fins[fin] : 0.0;
}

sim::StepInputs step_inputs(const PhysicsFaultInputs& faults, const sim::Vector3& water_current_ned_m_s,
                            const sim::ActuatorSetpoints& at_start, std::span<const sim::TimedSetpoints> changes) {
  sim::StepInputs in;
  in.at_start = at_start;
  in.changes = changes;
  in.current_ned_m_s = faults.current_ned_m_s.value_or(water_current_ned_m_s);
  in.actuator_faults = faults.actuators;
  in.leak_weight_N = faults.leak_N;
  in.leak_position_from_cb_m = faults.leak_at_m;
  return in;
}

}  // namespace lauv::bridge
