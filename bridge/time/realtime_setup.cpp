#include "time/realtime_setup.h"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace lauv::bridge {

namespace {

std::string allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return "?";
  std::string out;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &set)) continue;
    out += out.empty() ? fmt::format("{}", c) : fmt::format(",{}", c);
  }
  return out;
}

}  // namespace

std::string fifo_applied_text(int priority) { return fmt::format("SCHED_FIFO priority {}", priority); }
std::string fifo_not_permitted_text() {
  return "SCHED_FIFO not permitted: run as root or set an rtprio limit (ulimit -r / limits.conf), "
         "or grant CAP_SYS_NICE (containers: --cap-add=SYS_NICE)";
}
std::string mlockall_applied_text() { return "mlockall(MCL_CURRENT|MCL_FUTURE)"; }
std::string mlockall_not_permitted_text() {
  return "mlockall not permitted: run as root or raise the memlock limit (ulimit -l / limits.conf), "
         "or grant CAP_IPC_LOCK";
}
std::string affinity_applied_text(int cpu) { return fmt::format("CPU affinity {}", cpu); }

RealtimeOutcome apply_realtime(const RealtimeRequest& request) {
  RealtimeOutcome out;
  if (request.fifo_and_lock) {
    sched_param param{};
    param.sched_priority = request.priority;
    if (sched_setscheduler(0, SCHED_FIFO, &param) == 0) {
      out.applied.push_back(fifo_applied_text(request.priority));
    } else if (errno == EPERM) {
      out.warnings.push_back(fifo_not_permitted_text());
    } else {
      const int e = errno;
      out.warnings.push_back(fmt::format("SCHED_FIFO priority {} failed: {} (priorities: {}..{})", request.priority,
                                         std::strerror(e), sched_get_priority_min(SCHED_FIFO),
                                         sched_get_priority_max(SCHED_FIFO)));
    }
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      out.applied.push_back(mlockall_applied_text());
    } else if (errno == EPERM || errno == ENOMEM) {
      // ENOMEM: above RLIMIT_MEMLOCK without CAP_IPC_LOCK.
      out.warnings.push_back(mlockall_not_permitted_text());
    } else {
      out.warnings.push_back(fmt::format("mlockall failed: {}", std::strerror(errno)));
    }
  }
  if (request.cpu) {
    const int cpu = *request.cpu;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (cpu < 0 || cpu >= CPU_SETSIZE) {
      out.warnings.push_back(fmt::format("CPU affinity {} not possible: no such CPU (this process may use {})", cpu, allowed_cpus()));
    } else {
      CPU_SET(static_cast<std::size_t>(cpu), &set);
      if (sched_setaffinity(0, sizeof set, &set) == 0) {
        out.applied.push_back(affinity_applied_text(cpu));
      } else if (errno == EPERM) {
        out.warnings.push_back(fmt::format("CPU affinity {} not permitted: run as root or grant CAP_SYS_NICE", cpu));
      } else {
        const int e = errno;
        out.warnings.push_back(
            fmt::format("CPU affinity {} not possible: {} (this process may use {})", cpu, std::strerror(e), allowed_cpus()));
      }
    }
  }
  return out;
}

}  // namespace lauv::bridge
