// The bridge's self-measurement: StepTimingRecorder's counters on synthetic step sequences
// (exact overruns, missed deadlines, catch-up run lengths), and proof that recording does not
// allocate (a counting global operator new around a million samples).
#include "timing/step_timing_recorder.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

// Every allocation of this test binary goes through here (the array and aligned forms of the
// standard library call these unless replaced themselves).
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// (GCC 12 flags free() on memory from operator new once this is inlined into a new/delete
// pair; here operator new is malloc, so the pairing is right.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace lauv::bridge {
namespace {

constexpr std::int64_t kMs = 1000000;  // ns
constexpr std::int64_t kUs = 1000;

// One wake-up that runs steps k0.. with the given start and compute times.
struct Wake {
  std::int64_t first_step;
  std::int64_t wake_ns;      // when the first step starts
  std::int64_t compute_ns;   // each step
  int steps;
};

void run(StepTimingRecorder& r, const Wake& w) {
  r.begin_wake();
  std::int64_t t = w.wake_ns;
  for (int i = 0; i < w.steps; ++i) {
    const std::int64_t deadline = (w.first_step + i) * 10 * kMs;
    r.record_step(deadline, t, t + w.compute_ns);
    t += w.compute_ns;
  }
  r.end_wake();
}

TEST(StepTimingRecorder, OnTimeStepsHaveNoOverrunsAndNoMissedDeadlines) {
  StepTimingRecorder r(0.01);
  EXPECT_EQ(r.step_period_ns(), 10 * kMs);
  for (int k = 0; k < 1000; ++k) run(r, {k, k * 10 * kMs + 50 * kUs, 200 * kUs, 1});
  EXPECT_EQ(r.steps(), 1000u);
  EXPECT_EQ(r.overruns(), 0u);
  EXPECT_EQ(r.missed_deadlines(), 0u);
  EXPECT_EQ(r.wakes(), 1000u);
  EXPECT_EQ(r.catch_up_wakes(), 0u);
  EXPECT_EQ(r.longest_catch_up(), 1);
  EXPECT_EQ(r.wakes_with_steps(1), 1000u);
  EXPECT_EQ(r.wakes_with_steps(2), 0u);
  EXPECT_EQ(r.step_lateness().count(), 1000u);
  EXPECT_NEAR(r.step_lateness().max_s(), 50e-6, 1e-12);
  EXPECT_GE(r.step_lateness().quantile_s(0.5), 50e-6);
  EXPECT_LE(r.step_lateness().quantile_s(0.5), 50e-6 * 1.26);
  EXPECT_NEAR(r.step_compute().mean_s(), 200e-6, 1e-12);
}

TEST(StepTimingRecorder, ALateWakeRunsTheAccumulatorAndCountsWhatItMissed) {
  StepTimingRecorder r(0.01);
  run(r, {0, 100 * kUs, 300 * kUs, 1});  // step 0 on time
  // Steps 1, 2, 3 due at 10, 20, 30 ms; the wake-up comes at 35 ms: step 1 starts 25 ms late
  // (missed, and ends after step 2's deadline: overrun), step 2 15.3 ms late (missed,
  // overrun: ends after 30 ms), step 3 5.6 ms late (neither: ends at 35.9 < 40 ms).
  run(r, {1, 35 * kMs, 300 * kUs, 3});
  run(r, {4, 40 * kMs + 20 * kUs, 300 * kUs, 1});  // back on time
  EXPECT_EQ(r.steps(), 5u);
  EXPECT_EQ(r.missed_deadlines(), 2u);
  EXPECT_EQ(r.overruns(), 2u);
  EXPECT_EQ(r.wakes(), 3u);
  EXPECT_EQ(r.catch_up_wakes(), 1u);
  EXPECT_EQ(r.longest_catch_up(), 3);
  EXPECT_EQ(r.wakes_with_steps(1), 2u);
  EXPECT_EQ(r.wakes_with_steps(3), 1u);
  EXPECT_NEAR(r.step_lateness().max_s(), 25e-3, 1e-12);
}

TEST(StepTimingRecorder, ASlowStepOnTimeIsAnOverrunButNoMissedDeadline) {
  StepTimingRecorder r(0.01);
  run(r, {0, 1 * kMs, 12 * kMs, 1});  // starts 1 ms late, done at 13 ms > 10 ms
  EXPECT_EQ(r.overruns(), 1u);
  EXPECT_EQ(r.missed_deadlines(), 0u);
  EXPECT_EQ(r.catch_up_wakes(), 0u);
}

TEST(StepTimingRecorder, EdgesOneWholeStepLateIsMissedEndingAtTheNextDeadlineIsNoOverrun) {
  StepTimingRecorder r(0.01);
  r.begin_wake();
  r.record_step(0, 10 * kMs, 10 * kMs);          // exactly one step late: missed; ends at 10 ms: no overrun
  r.record_step(10 * kMs, 10 * kMs, 20 * kMs);   // on time, ends exactly at the next deadline: no overrun
  r.record_step(20 * kMs, 20 * kMs, 30 * kMs + 1);  // one ns past: overrun
  r.record_step(30 * kMs, 40 * kMs - 1, 40 * kMs - 1);  // 1 ns short of a whole step: not missed
  r.end_wake();
  EXPECT_EQ(r.missed_deadlines(), 1u);
  EXPECT_EQ(r.overruns(), 1u);
  EXPECT_EQ(r.wakes_with_steps(4), 1u);
}

TEST(StepTimingRecorder, WakesForFramesOnlyAndLongCatchUpsAreCountedApart) {
  StepTimingRecorder r(0.01);
  r.begin_wake();
  r.end_wake();  // woken for a frame's send time, no step due
  run(r, {0, 200 * kMs, 1 * kUs, 20});  // a 200 ms stall: 20 steps in one wake
  run(r, {20, 200 * kMs + 20 * kUs, 1 * kUs, StepTimingRecorder::kMaxRunLength});
  EXPECT_EQ(r.wakes_without_step(), 1u);
  EXPECT_EQ(r.wakes(), 2u);
  EXPECT_EQ(r.wakes_with_steps(StepTimingRecorder::kMaxRunLength), 2u);  // 16 and 20 steps: "16+"
  EXPECT_EQ(r.longest_catch_up(), 20);
  EXPECT_EQ(r.wakes_with_steps(0), 0u);
  EXPECT_EQ(r.wakes_with_steps(StepTimingRecorder::kMaxRunLength + 1), 0u);
  const auto c = r.counters_json();
  EXPECT_EQ(c["steps"], 36u);
  EXPECT_EQ(c["wakes_without_step"], 1u);
  EXPECT_EQ(c["longest_catch_up"], 20);
  EXPECT_EQ(c["steps_per_wake"].size(), 1u) << c.dump();
  EXPECT_EQ(c["steps_per_wake"]["16+"], 2u) << c.dump();
  EXPECT_DOUBLE_EQ(c["step_period_s"].get<double>(), 0.01);
}

TEST(StepTimingRecorder, UnpacedStepsAreNeverLateAndNeverOverrun) {
  StepTimingRecorder r(0.01);
  for (int i = 0; i < 10; ++i) r.record_unpaced_step(50 * kMs);  // slower than real time
  EXPECT_EQ(r.steps(), 10u);
  EXPECT_EQ(r.step_lateness().count(), 10u);
  EXPECT_EQ(r.step_lateness().max_s(), 0.0);
  EXPECT_EQ(r.overruns(), 0u);
  EXPECT_EQ(r.missed_deadlines(), 0u);
  EXPECT_EQ(r.wakes_with_steps(1), 10u);
  EXPECT_NEAR(r.step_compute().mean_s(), 0.05, 1e-12);
}

TEST(StepTimingRecorder, MetricsAreNamedForTheTimingFiles) {
  StepTimingRecorder r(0.01);
  r.record_frame_send(1e-4);
  r.record_serial_send(2e-4);
  r.record_command(3e-3);
  const auto m = r.metrics();
  ASSERT_EQ(m.size(), 5u);
  EXPECT_EQ(m[0].first, "step_lateness");
  EXPECT_EQ(m[1].first, "step_compute");
  EXPECT_EQ(m[2].first, "command_to_step");
  EXPECT_EQ(m[3].first, "frame_send_lateness");
  EXPECT_EQ(m[4].first, "serial_send_lateness");
  EXPECT_EQ(m[2].second->count(), 1u);
  EXPECT_EQ(m[3].second->count(), 1u);
  EXPECT_EQ(m[4].second->count(), 1u);
  const auto s = StepTimingRecorder::stats_json(r.command_to_step());
  for (const char* key : {"count", "mean_s", "p50_s", "p99_s", "p999_s", "max_s"}) EXPECT_TRUE(s.contains(key)) << key;
}

int* volatile g_sink = nullptr;

TEST(StepTimingRecorder, RecordingAMillionSamplesAllocatesNothing) {
  // The hook counts (so a zero below means something).
  const std::uint64_t before_probe = g_allocations.load();
  g_sink = new int(7);
  delete g_sink;
  ASSERT_EQ(g_allocations.load(), before_probe + 1);

  StepTimingRecorder r(0.01);
  const std::uint64_t before = g_allocations.load();
  std::int64_t t = 0;
  for (int i = 0; i < 1000000; ++i) {
    const std::int64_t deadline = static_cast<std::int64_t>(i) * 10 * kMs;
    if (i % 4 == 0) r.begin_wake();
    t = deadline + (i % 997) * kUs;  // 0 .. ~1 s late: every bucket
    r.record_step(deadline, t, t + (i % 31) * kUs);
    if (i % 4 == 3) r.end_wake();
    r.record_frame_send(static_cast<double>(i % 1000) * 1e-6);
    r.record_serial_send(static_cast<double>(i % 100) * 1e-5);
    r.record_command(static_cast<double>(i % 50) * 1e-3);
    if (i % 10 == 0) r.record_unpaced_step(i);
  }
  EXPECT_EQ(g_allocations.load(), before) << "recording allocated";
  EXPECT_EQ(r.steps(), 1100000u);
  EXPECT_EQ(r.frame_send_lateness().count(), 1000000u);
}

}  // namespace
}  // namespace lauv::bridge
