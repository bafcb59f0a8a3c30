// Benchmarks of the physics core: one 0.01 s step of one vehicle on ODE, the model's
// right-hand side alone, and a 60 s fast-mode run (real-time factor as a counter).
// Run: build/bin/lauv-bench-physics [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include "actuation.h"
#include "config/simulation_config.h"
#include "vehicle_simulation.h"

namespace {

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

void BM_PhysicsStep(benchmark::State& state) {
  const auto& c = config();
  lauv::sim::VehicleSimulation sim(c.vehicle, c.environment, c.step_s);
  sim.reset({lauv::sim::Vector3(0, 0, 20), {}, lauv::sim::Vector6::Zero()});
  const auto sp = cruise(c);
  for (auto _ : state) benchmark::DoNotOptimize(sim.step(sp).nu);
}
BENCHMARK(BM_PhysicsStep);

void BM_PhysicsStepAtTheSurface(benchmark::State& state) {
  // Partly emerged hull: the sliced buoyancy is evaluated every step.
  const auto& c = config();
  lauv::sim::VehicleSimulation sim(c.vehicle, c.environment, c.step_s);
  sim.reset({c.initial.position_ned_m, {}, lauv::sim::Vector6::Zero()});
  lauv::sim::ActuatorSetpoints idle;
  for (auto _ : state) benchmark::DoNotOptimize(sim.step(idle).nu);
}
BENCHMARK(BM_PhysicsStepAtTheSurface);

void BM_ModelRightHandSide(benchmark::State& state) {
  const auto& c = config();
  const lauv::sim::VehicleModel model(c.vehicle, c.environment);
  lauv::sim::ModelInputs in;
  in.nu << 1.5, 0.01, -0.01, 0.02, 0.01, 0.05;
  in.depth_m = 20;
  in.fin_angles_rad = {0.01, 0.02, 0.03, 0.04};
  in.thrust_N = 9.5;
  for (auto _ : state) benchmark::DoNotOptimize(model.evaluate(in).nu_dot);
}
BENCHMARK(BM_ModelRightHandSide);

void BM_FastRun60s(benchmark::State& state) {
  const auto& c = config();
  const auto sp = cruise(c);
  const int steps = static_cast<int>(60.0 / c.step_s);
  for (auto _ : state) {
    lauv::sim::VehicleSimulation sim(c.vehicle, c.environment, c.step_s);
    sim.reset({lauv::sim::Vector3(0, 0, 20), {}, lauv::sim::Vector6::Zero()});
    for (int i = 0; i < steps; ++i) sim.step(sp);
    benchmark::DoNotOptimize(sim.state().nu);
  }
  // Simulated seconds per wall-clock second.
  state.counters["real_time_factor"] = benchmark::Counter(60.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FastRun60s)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
