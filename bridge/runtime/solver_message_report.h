// ODE's solver messages (sim::take_solver_messages, e.g. "LCP internal error" when hulls pile
// up): counted, one warning on stderr at the first, an event at most once per virtual second.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace lauv::bridge {

class SolverMessageReport {
 public:
  using EventFn = std::function<void(double t_s, const std::string& kind, const std::string& detail)>;
  // Takes the messages of the step that ended at t_s.
  void take(double t_s, const EventFn& event);
  std::uint64_t count() const { return count_; }

 private:
  std::uint64_t count_ = 0;
  std::uint64_t unreported_ = 0;
  double next_event_s_ = 0.0;
};

}  // namespace lauv::bridge
