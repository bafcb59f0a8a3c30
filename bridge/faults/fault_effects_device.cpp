// What the device twins sample (device faults) and what the physics does (physics faults).
#include <cmath>
#include <numbers>

#include "angle_units.h"
#include "fault_engine.h"
#include "faults/scenario_loader.h"
#include "kinematics.h"

namespace lauv::bridge {

namespace {
using sim::kRadPerDeg;

// Adds delta (in the field's unit: m, m/s, deg, deg/s) to one field of the state.
void offset_field(sim::VehicleState& s, int variable, double delta) {
  switch (variable) {
    case 1: s.position_ned_m.z() += delta; break;
    case 2: s.position_ned_m.x() += delta; break;
    case 3: s.position_ned_m.y() += delta; break;
    case 4: s.euler.phi_rad += delta * kRadPerDeg; break;
    case 5: s.euler.theta_rad += delta * kRadPerDeg; break;
    case 6: s.euler.psi_rad += delta * kRadPerDeg; break;
    case 7: s.nu(0) += delta; break;
    case 8: s.nu(1) += delta; break;
    case 9: s.nu(2) += delta; break;
    case 10: s.nu(3) += delta * kRadPerDeg; break;
    case 11: s.nu(4) += delta * kRadPerDeg; break;
    case 12: s.nu(5) += delta * kRadPerDeg; break;
    default: break;
  }
}
}  // namespace

const sim::VehicleState& FaultEngine::truth_for(const std::string& device, const sim::VehicleState& truth) {
  if (active_count_ == 0) return truth;
  sim::VehicleState* view = nullptr;
  bool attitude_changed = false;
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive || e.spec.target.device != device) continue;
    const FaultKind k = e.spec.kind;
    if (!is_device_fault(k)) continue;
    if (view == nullptr) {
      view = &device_views_[device];
      *view = truth;
    }
    const int field = Condition::variable_index(e.spec.target.field);
    const double elapsed_s = truth.time_s - e.on_s;
    switch (k) {
      case FaultKind::kFrozen:
        // Serial devices sample a frozen world (CAN devices' frames are frozen as sent).
        if (e.frozen) {
          *view = *e.frozen;
          view->time_s = truth.time_s;
          attitude_changed = false;  // the frozen state is consistent as it is
        }
        break;
      case FaultKind::kBias: offset_field(*view, field, e.spec.params.value); break;
      case FaultKind::kDrift: offset_field(*view, field, e.spec.params.rate * elapsed_s); break;
      case FaultKind::kNoise: offset_field(*view, field, e.spec.params.sigma * e.random.normal()); break;
      case FaultKind::kSpikes:
        if (e.random.uniform() < e.spec.params.probability) {
          offset_field(*view, field, e.random.uniform() < 0.5 ? -e.spec.params.magnitude : e.spec.params.magnitude);
          ++e.frames_touched;
        }
        break;
      case FaultKind::kGpsNoFix:
        // The receiver's antenna under water: no satellites, exactly the no-fix output.
        view->position_ned_m.z() = std::max(view->position_ned_m.z(), 100.0);
        break;
      default: break;
    }
    if (field >= 4 && field <= 6) attitude_changed = true;
  }
  if (view == nullptr) return truth;
  if (attitude_changed) view->body_to_earth = sim::rotation_from_euler(view->euler);
  return *view;
}

void FaultEngine::apply_physics(double t_s, sim::VehicleSimulation& simulation) {
  if (restore_current_) {
    simulation.set_current_ned(*restore_current_);
    restore_current_.reset();
  }
  sim::ActuatorFaults actuators;
  actuators.fins.resize(run_.fin_count);
  double leak_N = 0.0;
  sim::Vector3 leak_at = sim::Vector3::Zero();
  for (const auto& e : entries_) {
    if (e.state != FaultState::kActive || !is_physics_fault(e.spec.kind)) continue;
    const auto& p = e.spec.params;
    const auto fin = static_cast<std::size_t>(std::max(e.spec.target.fin, 0));
    switch (e.spec.kind) {
      case FaultKind::kFinStuck: actuators.fins[fin].stuck_rad = e.stuck_rad; break;
      case FaultKind::kFinSlow: actuators.fins[fin].slew_rate_rad_s = p.slew_deg_s * kRadPerDeg; break;
      case FaultKind::kThrustLoss: actuators.thrust_fraction *= p.value; break;
      case FaultKind::kThrusterDead: actuators.motor_dead = true; break;
      case FaultKind::kThrusterReversed: actuators.motor_reversed = true; break;
      case FaultKind::kLeak:
        leak_N += std::min(p.max_N, p.rate_N_s * (t_s - e.on_s));
        leak_at = sim::Vector3(p.position_m[0], p.position_m[1], p.position_m[2]);
        break;
      default: break;
    }
  }
  simulation.set_actuator_faults(actuators);
  // Several leaks at once add up, to no more than one hull full of water.
  simulation.set_leak(std::min(leak_N, kMaxLeakWeight_N), leak_at);
}

}  // namespace lauv::bridge
