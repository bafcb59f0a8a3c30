// What the device twins sample: the truth, or a view of it the sampling faults changed.
#include "fault_engine.h"
#include "kinematics.h"

namespace lauv::bridge {

const sim::VehicleState& FaultEngine::truth_for(const std::string& device, const sim::VehicleState& truth) {
  if (active_count_ == 0) return truth;
  sim::VehicleState* view = nullptr;
  bool attitude_changed = false;
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive || e.spec.target.device != device || !e.spec.kind->samples) continue;
    if (view == nullptr) {
      view = &device_views_[device];
      *view = truth;
    }
    const int field = Condition::variable_index(e.spec.target.field);
    SampleView sample{truth, *view, attitude_changed, field, truth.time_s - e.on_s};
    e.effect->sample(e, sample);
    if (field >= 4 && field <= 6) attitude_changed = true;
  }
  if (view == nullptr) return truth;
  if (attitude_changed) view->body_to_earth = sim::rotation_from_euler(view->euler);
  return *view;
}

}  // namespace lauv::bridge
