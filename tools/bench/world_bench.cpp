// Benchmarks of the multi-vehicle world's physics: one 0.01 s step of N vehicles in one ODE
// world (one hash space, their contacts), N = 1, 8, 64, 256; cost per vehicle should stay flat.
// Run: build/bin/lauv-bench-world [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <vector>

#include "actuation.h"
#include "config/simulation_config.h"
#include "world_simulation.h"

namespace {

const lauv::bridge::SimulationConfig& config() {
  static const auto c = lauv::bridge::load_simulation_config(LAUV_SOURCE_DIR "/config/lauv.yaml");
  return c;
}

void BM_WorldStep(benchmark::State& state) {
  const auto& c = config();
  const int n = static_cast<int>(state.range(0));
  auto environment = c.environment;
  environment.seabed_enabled = true;  // every hull against the seabed too
  lauv::sim::WorldSimulation world(environment, c.step_s);
  std::vector<lauv::sim::ActuatorSetpoints> setpoints;
  for (int i = 0; i < n; ++i) {
    // A grid 20 m apart at 10 m depth, cruising: no contacts, the broad phase still looks.
    lauv::sim::Vector6 nu = lauv::sim::Vector6::Zero();
    nu(0) = 1.5;
    world.add_vehicle(c.vehicle, environment, {lauv::sim::Vector3(20.0 * (i % 8), 20.0 * (i / 8), 10.0), {}, nu});
    lauv::sim::ActuatorSetpoints sp;
    sp.propeller_rpm = 1150;
    sp.fin_angles_rad = lauv::sim::FinMixer(c.vehicle.tail).mix(0.02, 0.05, 0.0);
    setpoints.push_back(sp);
  }
  for (auto _ : state) benchmark::DoNotOptimize(world.step(setpoints).size());
  state.counters["vehicles"] = n;
  state.counters["us_per_vehicle_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  // Virtual seconds per wall second with nothing else to do: the physics' ceiling.
  state.counters["physics_rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * c.step_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WorldStep)->Arg(1)->Arg(8)->Arg(64)->Arg(256);

}  // namespace

BENCHMARK_MAIN();
