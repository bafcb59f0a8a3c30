// The bridge measures itself: every physics step's deadline against its actual start
// (lateness), its compute time, how many steps each wake-up of the accumulator ran
// (catch-up), overruns and missed deadlines; every frame a twin sends (nominal against
// actual send time) and every command (kernel receive time -> the step that applies it).
// Fixed storage only: recording never allocates and never does I/O, so it can sit in the
// step path (tests/timing/step_timing_recorder_test.cpp counts operator new; the overhead is
// benchmarked in tools/bench/step_timing_bench.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "timing/latency_histogram.h"

namespace lauv::bridge {

class StepTimingRecorder {
 public:
  // Run lengths 1 .. kMaxRunLength - 1 are counted exactly, longer ones in the last slot.
  static constexpr int kMaxRunLength = 16;

  explicit StepTimingRecorder(double step_period_s)
      : step_period_ns_(static_cast<std::int64_t>(step_period_s * 1e9 + 0.5)) {}

  // One wake-up of the accumulator: begin_wake(), record_step() for each step it runs,
  // end_wake(). Times are CLOCK_MONOTONIC nanoseconds: deadline_ns when the step was due,
  // start_ns when it started (the wake-up, for the first one), end_ns when it was done.
  void begin_wake() { run_length_ = 0; }
  void record_step(std::int64_t deadline_ns, std::int64_t start_ns, std::int64_t end_ns) {
    const std::int64_t lateness_ns = start_ns - deadline_ns;
    step_lateness_.record(static_cast<double>(lateness_ns) * 1e-9);
    step_compute_.record(static_cast<double>(end_ns - start_ns) * 1e-9);
    ++steps_;
    ++run_length_;
    if (end_ns > deadline_ns + step_period_ns_) ++overruns_;   // finished after the next deadline
    if (lateness_ns >= step_period_ns_) ++missed_deadlines_;   // started after its whole slot
  }
  void end_wake() {
    if (run_length_ == 0) {
      ++wakes_without_step_;  // woken for a frame's send time only
      return;
    }
    ++wakes_;
    ++steps_per_wake_[static_cast<std::size_t>(run_length_ < kMaxRunLength ? run_length_ : kMaxRunLength)];
    if (run_length_ > 1) ++catch_up_wakes_;
    if (run_length_ > longest_catch_up_) longest_catch_up_ = run_length_;
  }
  // Fast mode: no wall deadline, so a step is never late (lateness 0, one step per wake);
  // the compute time is real; no overruns or missed deadlines without deadlines.
  void record_unpaced_step(std::int64_t compute_ns) {
    step_lateness_.record(0.0);
    step_compute_.record(static_cast<double>(compute_ns) * 1e-9);
    ++steps_;
    ++wakes_;
    ++steps_per_wake_[1];
    if (longest_catch_up_ < 1) longest_catch_up_ = 1;
  }

  // A CAN frame on the bus: actual send time minus its nominal time (virtual seconds).
  void record_frame_send(double lateness_s) { frame_send_lateness_.record(lateness_s); }
  // A write to a serial line: actual time minus the nominal departure of its first byte.
  void record_serial_send(double lateness_s) { serial_send_lateness_.record(lateness_s); }
  // A command: kernel receive timestamp -> the step in which it took effect.
  void record_command(double latency_s) { command_to_step_.record(latency_s); }

  const LatencyHistogram& step_lateness() const { return step_lateness_; }
  const LatencyHistogram& step_compute() const { return step_compute_; }
  const LatencyHistogram& command_to_step() const { return command_to_step_; }
  const LatencyHistogram& frame_send_lateness() const { return frame_send_lateness_; }
  const LatencyHistogram& serial_send_lateness() const { return serial_send_lateness_; }

  std::int64_t step_period_ns() const { return step_period_ns_; }
  std::uint64_t steps() const { return steps_; }
  std::uint64_t overruns() const { return overruns_; }
  std::uint64_t missed_deadlines() const { return missed_deadlines_; }
  std::uint64_t wakes() const { return wakes_; }  // wake-ups that ran at least one step
  std::uint64_t wakes_without_step() const { return wakes_without_step_; }
  std::uint64_t catch_up_wakes() const { return catch_up_wakes_; }  // ran more than one step
  int longest_catch_up() const { return longest_catch_up_; }
  // Wake-ups that ran exactly n steps (n = kMaxRunLength: that many or more); 0 outside 1..kMaxRunLength.
  std::uint64_t wakes_with_steps(int n) const {
    return n >= 1 && n <= kMaxRunLength ? steps_per_wake_[static_cast<std::size_t>(n)] : 0;
  }

  // For the files, the status line and the control socket (these allocate: not in the step path).
  // The histograms by name, as write_timing_files() takes them.
  std::vector<std::pair<std::string, const LatencyHistogram*>> metrics() const;
  // {"steps", "overruns", "missed_deadlines", "wakes", "wakes_without_step", "catch_up_wakes",
  //  "longest_catch_up", "steps_per_wake": {"1": n, ..., "16+": n} (non-zero only), "step_period_s"}
  nlohmann::ordered_json counters_json() const;
  // Statistics of one histogram: count, mean_s, p50_s, p99_s, p999_s, max_s.
  static nlohmann::ordered_json stats_json(const LatencyHistogram& h);

 private:
  std::int64_t step_period_ns_;
  LatencyHistogram step_lateness_;
  LatencyHistogram step_compute_;
  LatencyHistogram command_to_step_;
  LatencyHistogram frame_send_lateness_;
  LatencyHistogram serial_send_lateness_;
  std::array<std::uint64_t, kMaxRunLength + 1> steps_per_wake_{};
  std::uint64_t steps_ = 0;
  std::uint64_t overruns_ = 0;
  std::uint64_t missed_deadlines_ = 0;
  std::uint64_t wakes_ = 0;
  std::uint64_t wakes_without_step_ = 0;
  std::uint64_t catch_up_wakes_ = 0;
  int longest_catch_up_ = 0;
  int run_length_ = 0;
};

}  // namespace lauv::bridge
