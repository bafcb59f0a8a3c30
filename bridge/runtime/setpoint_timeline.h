// The actuator set-points with the times they took effect: twins change the set-points when
// a command arrives (between steps, at the command's arrival time); the physics step takes
// the changes inside it and integrates the actuators piecewise, so a command acts from the
// instant it arrived, not from the next step.
#pragma once

#include <span>
#include <vector>

#include "actuator_dynamics.h"

namespace lauv::bridge {

class SetpointTimeline {
 public:
  explicit SetpointTimeline(sim::ActuatorSetpoints initial) : applied_(std::move(initial)) {}

  // The set-points are now `latest` from virtual time t_s on (a no-op when nothing changed).
  // Times never go back: a change stamped before the last one takes the last one's time.
  void record(double t_s, const sim::ActuatorSetpoints& latest) {
    const sim::ActuatorSetpoints& last = changes_.empty() ? applied_ : changes_.back().setpoints;
    if (same(last, latest)) return;
    if (!changes_.empty() && t_s <= changes_.back().t_s) {
      changes_.back().setpoints = latest;  // two changes at one instant: the later one holds
      return;
    }
    changes_.push_back({t_s, latest});
  }
  // What holds at the start of the step, and the changes before t_end_s (ascending).
  const sim::ActuatorSetpoints& at_step_start() const { return applied_; }
  std::span<const sim::TimedSetpoints> changes_before(double t_end_s) const {
    std::size_t n = 0;
    while (n < changes_.size() && changes_[n].t_s < t_end_s) ++n;
    return {changes_.data(), n};
  }
  // The step is done: its changes are history, the last of them holds from now on.
  void step_done(double t_end_s) {
    std::size_t n = changes_before(t_end_s).size();
    if (n == 0) return;
    applied_ = changes_[n - 1].setpoints;
    changes_.erase(changes_.begin(), changes_.begin() + static_cast<std::ptrdiff_t>(n));
  }
  std::size_t pending() const { return changes_.size(); }

  static bool same(const sim::ActuatorSetpoints& a, const sim::ActuatorSetpoints& b) {
    return a.fin_angles_rad == b.fin_angles_rad && a.propeller_rpm == b.propeller_rpm && a.thrust_N == b.thrust_N;
  }

 private:
  sim::ActuatorSetpoints applied_;
  std::vector<sim::TimedSetpoints> changes_;
};

}  // namespace lauv::bridge
