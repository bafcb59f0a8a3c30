// `lauv-hil run --rt`: the OS side of real-time pacing for bench HIL. SCHED_FIFO at a
// priority, mlockall(MCL_CURRENT | MCL_FUTURE) (no page faults in the step path) and CPU
// affinity (pin the loop to an isolated core). Each step that the OS refuses becomes a
// warning naming what was not permitted and how to allow it; the run goes on without it.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace lauv::bridge {

struct RealtimeRequest {
  bool fifo_and_lock = false;  // --rt: SCHED_FIFO + mlockall
  int priority = 80;           // --rt-priority (1..99)
  std::optional<int> cpu;      // --cpu N: pin the calling thread to CPU N
};

struct RealtimeOutcome {
  std::vector<std::string> applied;   // e.g. "SCHED_FIFO priority 80"
  std::vector<std::string> warnings;  // e.g. "SCHED_FIFO not permitted: run as root or ..."
};

// The exact texts (tests compare against them).
std::string fifo_applied_text(int priority);          // "SCHED_FIFO priority N"
std::string fifo_not_permitted_text();                // "SCHED_FIFO not permitted: ..."
std::string mlockall_applied_text();                  // "mlockall(MCL_CURRENT|MCL_FUTURE)"
std::string mlockall_not_permitted_text();            // "mlockall not permitted: ..."
std::string affinity_applied_text(int cpu);           // "CPU affinity N"

// Applies what is asked to the calling thread (the runner's only thread; threads it starts
// later inherit it). Never throws: what failed is in warnings.
RealtimeOutcome apply_realtime(const RealtimeRequest& request);

}  // namespace lauv::bridge
