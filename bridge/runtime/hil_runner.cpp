// The scheduler: steps, wakes and the pacer (the picture is in hil_runner.h). The run's
// setup and end are in run_lifecycle.cpp, control in runner_control.cpp, reports in
// run_report.cpp.
#include "hil_runner.h"

#include <algorithm>

#include <fmt/format.h>

#include "runtime/exit_status.h"

namespace lauv::bridge {

void HilRunner::deadlines_changed() {
  if (running_ && clock_.realtime() && !stopping_ && !paused_) timer_.arm(earliest_deadline_s());
}

double HilRunner::earliest_deadline_s() const {
  double t = next_step_end_s();
  for (const auto& v : vehicles_) t = std::min(t, v->earliest_deadline_s());
  return t;
}

void HilRunner::event_all(double t_s, const std::string& kind, const std::string& detail) {
  for (auto& v : vehicles_) v->logs().event(t_s, "bridge", kind, detail);
}

// One physics step, [t_k, t_k+1), computed when its end is due: each vehicle's faults and
// commands (from their arrival times), one ODE step for the world, then each vehicle's twins
// sample the new truth and queue what they send until the next step.
void HilRunner::step() {
  const double t_start = now_s();
  const double t_end = next_step_end_s();
  clock_.resync();
  for (auto& v : vehicles_) {
    try {
      v->begin_step(t_start, t_end);
    } catch (const sim::DivergedError& e) {
      // A diverged state stops the run (kExitDiverged), logs and summary written, before ODE.
      const std::string what = is_world() ? fmt::format("vehicle {}: {}", v->name(), e.what()) : e.what();
      fmt::print(stderr, "lauv-hil: {}\n", what);
      event_all(t_start, "diverged", what);
      exit_code_ = kExitDiverged;
      stop("diverged");
      return;
    }
  }
  const std::vector<sim::WorldContact>& contacts = world_.finish_step();
  solver_messages_.take(t_end, [this](double t, const std::string& kind, const std::string& detail) { event_all(t, kind, detail); });
  ++steps_done_;
  for (auto& v : vehicles_) v->end_step(step_s());
  after_physics(contacts, t_end);
  if (options_.duration_s > 0.0 && t_end >= options_.duration_s - 1e-9) stop("duration reached");
}

// The world's part after a step: an event for each contact that started, the pings between
// vehicles, and world.csv.
void HilRunner::after_physics(const std::vector<sim::WorldContact>& contacts, double t_s) {
  contacts_.report(contacts, t_s, vehicles_, world_logs_.get());
  if (web_) feed_web(t_s);
  if (!is_world()) return;
  acoustics_.exchange(vehicles_);
  for (const auto& v : vehicles_) world_logs_->vehicle_row(t_s, v->name(), v->simulation().state());
}

void HilRunner::run_due(double t_s) {
  for (auto& v : vehicles_) v->run_due(t_s);
}

// The timer fired (real time: the earliest deadline's wall instant came; fast mode: at once,
// the clock moved to the next step's end). Every step whose end has come runs (a catch-up
// after a late wake, bounded), then everything else due by the horizon, then the timer again.
void HilRunner::wake() {
  if (stopping_ || paused_) return;
  const bool paced = clock_.realtime();
  if (paced)
    for (auto& v : vehicles_) v->step_timing().begin_wake();
  const std::int64_t wake_start_ns = Clock::monotonic_now_ns();
  int steps_this_wake = 0;
  while (!stopping_ && !paused_ && steps_this_wake < kMaxStepsPerWake &&
         Clock::monotonic_now_ns() - wake_start_ns < static_cast<std::int64_t>(kMaxWakeWork_s * 1e9)) {
    if (!clock_.reached(next_step_end_s())) break;
    ++steps_this_wake;
    const std::int64_t deadline_ns = clock_.deadline_ns(next_step_end_s());
    const std::int64_t start_ns = Clock::monotonic_now_ns();
    if (paced) {
      max_lateness_s_ = std::max(max_lateness_s_, static_cast<double>(start_ns - deadline_ns) * 1e-9);
      note_lateness(static_cast<double>(start_ns - deadline_ns) * 1e-9);
    }
    // (No io_.poll() here: Asio forbids polling from inside run(); input arriving during a
    // catch-up is taken by its handler right after, at its arrival time.)
    step();
    const std::int64_t end_ns = Clock::monotonic_now_ns();
    for (auto& v : vehicles_) {
      if (paced) {
        v->step_timing().record_step(deadline_ns, start_ns, end_ns);
      } else {
        v->step_timing().record_unpaced_step(end_ns - start_ns);
      }
    }
  }
  if (paced)
    for (auto& v : vehicles_) v->step_timing().end_wake();
  // Real time: what is due now. Fast mode: nothing can arrive before the next step (input
  // from outside is taken between wakes), so everything due by then leaves now, stamped
  // with its own virtual time.
  run_due(paced ? clock_.now_s() : now_s() + step_s());
  if (paced || steps_done_ % 100 == 0) housekeeping();
  arm_next_wake();
}

// The pacer: real time sleeps to the earliest deadline; fast mode does not sleep, the clock
// jumps to the next step's end (after the handlers that are ready: control, links, signals).
void HilRunner::arm_next_wake() {
  if (stopping_ || paused_) return;
  if (clock_.realtime()) {
    timer_.arm(earliest_deadline_s());
    return;
  }
  if (fast_wake_posted_) return;
  fast_wake_posted_ = true;
  boost::asio::post(io_, [this] {
    fast_wake_posted_ = false;
    clock_.advance_to(next_step_end_s());
    wake();
  });
}

void HilRunner::flush_logs(bool run_over) {
  for (auto& v : vehicles_) v->flush_logs(run_over);
  if (world_logs_) world_logs_->flush();
}

void HilRunner::housekeeping() {
  flush_logs();
  report_log_write_failures();
  if (Clock::monotonic_now_ns() >= next_status_ns_) {
    print_status(false);
    next_status_ns_ = Clock::monotonic_now_ns() + static_cast<std::int64_t>(options_.status_period_s * 1e9);
  }
}

void HilRunner::note_lateness(double late_s) {
  if (const auto warning = behind_.note(late_s, Clock::monotonic_now_ns())) warn_all("behind_real_time", *warning);
}

void HilRunner::stop(const std::string& why) {
  if (stopping_) return;
  stopping_ = true;
  event_all(now_s(), "stop", why);
  timer_.cancel();
  signals_.cancel();
  io_.stop();
}

WorldRunInfo HilRunner::run_info() const {
  return WorldRunInfo{options_.realtime, clock_.speedup(),          paused_,          steps_done_,
                      max_lateness_s_,   clock_step_watch_.steps(), behind_.warnings(), rt_outcome_};
}

}  // namespace lauv::bridge
