#include "runtime/solver_message_report.h"

#include <fmt/format.h>

#include "logging/log_text.h"
#include "physics_world.h"

namespace lauv::bridge {

void SolverMessageReport::take(double t_s, const EventFn& event) {
  const sim::SolverMessages m = sim::take_solver_messages();
  if (m.count == 0) return;
  const std::string text = m.texts.empty() ? std::string("a message") : log_text(m.texts.front());
  if (count_ == 0)
    fmt::print(stderr, "lauv-hil: warning: the physics' contact solver: {} at t = {:.2f} s (hulls piled up or overlapping?); "
                       "events.jsonl has them as physics_solver, summary.json counts them\n",
               text, t_s);
  count_ += m.count;
  unreported_ += m.count;
  if (t_s < next_event_s_) return;
  event(t_s, "physics_solver",
        fmt::format("{} ({} message{} since the last such event, {} in all)", text, unreported_, unreported_ == 1 ? "" : "s",
                    count_));
  unreported_ = 0;
  next_event_s_ = t_s + 1.0;
}

}  // namespace lauv::bridge
