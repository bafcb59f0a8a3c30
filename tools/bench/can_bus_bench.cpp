// The CAN bus model's cost per frame (release, arbitration, hand-out), and wire_bits alone:
// what classic bus timing adds to the loop thread for each frame the twins send.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bus/can_bus_model.h"
#include "frame_bits.h"

namespace {

std::vector<lauv::can::CanFrame> random_frames(std::size_t n) {
  std::mt19937 random(5);
  std::vector<lauv::can::CanFrame> frames(n);
  for (auto& f : frames) {
    f.id = random() & 0x7FFu;
    f.len = 8;
    for (auto& b : f.data) b = static_cast<std::uint8_t>(random());
  }
  return frames;
}

void BM_WireBits(benchmark::State& state) {
  const auto frames = random_frames(1024);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(lauv::can::wire_bits(frames[i++ & 1023]).total_bits);
}
BENCHMARK(BM_WireBits);

// Frames from six nodes at the given load (percent of the bus), each released, decided and handed out.
void BM_BusModelPerFrame(benchmark::State& state) {
  const auto frames = random_frames(1024);
  lauv::bridge::CanBusModel bus(500000.0);
  std::vector<int> nodes;
  for (int k = 0; k < 6; ++k) nodes.push_back(bus.add_node("N" + std::to_string(k)));
  const double gap_s = 125.0 / 500000.0 / (static_cast<double>(state.range(0)) / 100.0);
  std::vector<lauv::bridge::CanTransmission> out;
  double t = 0.0;
  std::size_t i = 0;
  for (auto _ : state) {
    t += gap_s;
    bus.release(nodes[i % 6], frames[i & 1023], t, i);
    ++i;
    out.clear();
    bus.advance(t, t, out);
    benchmark::DoNotOptimize(out.size());
  }
  state.counters["waiting"] = static_cast<double>(bus.waiting());
}
BENCHMARK(BM_BusModelPerFrame)->Arg(10)->Arg(50)->Arg(90);

}  // namespace

BENCHMARK_MAIN();
