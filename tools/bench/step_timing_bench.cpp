// The cost of the bridge measuring itself (the goal: < 1 us per step): the physics step alone
// and with the instrumentation the runner's wake() adds around each step (two CLOCK_MONOTONIC
// reads, StepTimingRecorder::record_step, begin/end of the wake), plus the instrumentation
// alone, a frame send record and the status line's p99.
// Run: build/bin/lauv-bench-step-timing [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include "actuation.h"
#include "config/simulation_config.h"
#include "time/clock.h"
#include "timing/step_timing_recorder.h"
#include "vehicle_simulation.h"

namespace {

using lauv::bridge::Clock;
using lauv::bridge::StepTimingRecorder;

const lauv::bridge::SimulationConfig& config() {
  static const auto c = lauv::bridge::load_simulation_config(LAUV_SOURCE_DIR "/config/lauv.yaml");
  return c;
}

lauv::sim::ActuatorSetpoints cruise(const lauv::bridge::SimulationConfig& c) {
  lauv::sim::ActuatorSetpoints sp;
  sp.propeller_rpm = 1150;
  sp.fin_angles_rad = lauv::sim::FinMixer(c.vehicle.tail).mix(0.02, 0.05, 0.0);
  return sp;
}

void BM_StepWithoutInstrumentation(benchmark::State& state) {
  const auto& c = config();
  lauv::sim::VehicleSimulation sim(c.vehicle, c.environment, c.step_s);
  sim.reset({lauv::sim::Vector3(0, 0, 20), {}, lauv::sim::Vector6::Zero()});
  const auto sp = cruise(c);
  for (auto _ : state) benchmark::DoNotOptimize(sim.step(sp).nu);
}
BENCHMARK(BM_StepWithoutInstrumentation);

void BM_StepWithInstrumentation(benchmark::State& state) {
  const auto& c = config();
  lauv::sim::VehicleSimulation sim(c.vehicle, c.environment, c.step_s);
  sim.reset({lauv::sim::Vector3(0, 0, 20), {}, lauv::sim::Vector6::Zero()});
  const auto sp = cruise(c);
  StepTimingRecorder recorder(c.step_s);
  Clock pacer(true);
  pacer.start();
  long long steps = 0;
  for (auto _ : state) {
    // As in HilRunner::wake(): the deadline, a clock read at the start, one at the end.
    recorder.begin_wake();
    const std::int64_t deadline_ns = pacer.deadline_ns(static_cast<double>(steps) * c.step_s);
    const std::int64_t start_ns = Clock::monotonic_now_ns();
    benchmark::DoNotOptimize(sim.step(sp).nu);
    recorder.record_step(deadline_ns, start_ns, Clock::monotonic_now_ns());
    recorder.end_wake();
    ++steps;
  }
  benchmark::DoNotOptimize(recorder.steps());
}
BENCHMARK(BM_StepWithInstrumentation);

void BM_InstrumentationAlone(benchmark::State& state) {
  StepTimingRecorder recorder(0.01);
  Clock pacer(true);
  pacer.start();
  long long steps = 0;
  for (auto _ : state) {
    recorder.begin_wake();
    const std::int64_t deadline_ns = pacer.deadline_ns(static_cast<double>(steps) * 0.01);
    const std::int64_t start_ns = Clock::monotonic_now_ns();
    recorder.record_step(deadline_ns, start_ns, Clock::monotonic_now_ns());
    recorder.end_wake();
    ++steps;
  }
  benchmark::DoNotOptimize(recorder.steps());
}
BENCHMARK(BM_InstrumentationAlone);

void BM_RecordFrameSend(benchmark::State& state) {
  // transmit(): one clock read and one histogram record per frame.
  StepTimingRecorder recorder(0.01);
  Clock pacer(true);
  pacer.start();
  double t = 0.0;
  for (auto _ : state) {
    recorder.record_frame_send(pacer.wall_elapsed_s() - t);
    t += 1e-6;
  }
  benchmark::DoNotOptimize(recorder.frame_send_lateness().count());
}
BENCHMARK(BM_RecordFrameSend);

void BM_StatusLineP99(benchmark::State& state) {
  // Not in the step path (twice a second), for scale: a quantile walks the 62 buckets.
  StepTimingRecorder recorder(0.01);
  for (int i = 0; i < 100000; ++i) recorder.record_frame_send(static_cast<double>(i % 1000) * 1e-5);
  for (auto _ : state) benchmark::DoNotOptimize(recorder.frame_send_lateness().quantile_s(0.99));
}
BENCHMARK(BM_StatusLineP99);

}  // namespace

BENCHMARK_MAIN();
