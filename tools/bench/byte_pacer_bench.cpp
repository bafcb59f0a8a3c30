// The UART byte pacer with a large queue: one push (a block due at a random time among the
// waiting ones, the worst case for ordering) and one pop per iteration, the queue held at
// N bytes. BytePacer (a multimap of blocks, O(log n) a push) against a deque of bytes whose
// every push re-times all bytes after its insertion point (O(n)), kept here only to measure
// the difference.
// Run: build/bin/lauv-bench-byte-pacer [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <deque>
#include <limits>
#include <random>
#include <vector>

#include "transport/byte_pacer.h"

namespace {

class DequeBytePacer {  // the O(n) design BytePacer is measured against
 public:
  explicit DequeBytePacer(int baud) : byte_time_s_(10.0 / baud) {}
  void push(const std::uint8_t* bytes, std::size_t n, double t_send_s) {
    std::size_t at = queue_.size();
    for (std::size_t i = 1; i < queue_.size(); ++i)
      if (queue_[i].first_of_block && queue_[i].block_start_s > t_send_s) {
        at = i;
        break;
      }
    if (!queue_.empty() && queue_.front().first_of_block && queue_.front().block_start_s > t_send_s) at = 0;
    std::vector<QueuedByte> block(n);
    for (std::size_t i = 0; i < n; ++i) block[i] = {0.0, bytes[i], t_send_s, i == 0};
    queue_.insert(queue_.begin() + static_cast<std::ptrdiff_t>(at), block.begin(), block.end());
    double free_at = at == 0 ? wire_free_at_s_ : queue_[at - 1].departure_s + byte_time_s_;
    for (std::size_t i = at; i < queue_.size(); ++i) {
      queue_[i].departure_s = queue_[i].first_of_block ? std::max(queue_[i].block_start_s, free_at) : free_at;
      free_at = queue_[i].departure_s + byte_time_s_;
    }
  }
  std::size_t pop_due(double t_s, std::vector<std::uint8_t>& out) {
    std::size_t n = 0;
    while (!queue_.empty() && queue_.front().departure_s <= t_s) {
      out.push_back(queue_.front().value);
      wire_free_at_s_ = queue_.front().departure_s + byte_time_s_;
      queue_.pop_front();
      ++n;
    }
    return n;
  }
  double next_departure_s() const {
    return queue_.empty() ? std::numeric_limits<double>::infinity() : queue_.front().departure_s;
  }

 private:
  struct QueuedByte {
    double departure_s;
    std::uint8_t value;
    double block_start_s;
    bool first_of_block;
  };
  std::deque<QueuedByte> queue_;
  double byte_time_s_;
  double wire_free_at_s_ = 0.0;
};

template <class Pacer>
Pacer make_pacer() {
  if constexpr (std::is_same_v<Pacer, lauv::bridge::BytePacer>) {
    return Pacer(115200, 10, std::size_t{1} << 26);  // no cap: the queue's own cost
  } else {
    return Pacer(115200);
  }
}

// Queue of N one-byte blocks due over the next second; each iteration pushes one at a
// random time in that second and sends the byte due first.
template <class Pacer>
void BM_PushPop(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Pacer pacer = make_pacer<Pacer>();
  std::mt19937_64 random(1);
  std::uniform_real_distribution<double> in_a_second(0.0, 1.0);
  const std::uint8_t byte = 0x55;
  for (std::size_t i = 0; i < n; ++i) pacer.push(&byte, 1, 1.0 + in_a_second(random));
  std::vector<std::uint8_t> out;
  out.reserve(16);
  double t_s = 0.0;
  for (auto _ : state) {
    pacer.push(&byte, 1, t_s + 1.0 + in_a_second(random));
    out.clear();
    t_s = pacer.next_departure_s();
    benchmark::DoNotOptimize(pacer.pop_due(t_s, out));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_TEMPLATE(BM_PushPop, lauv::bridge::BytePacer)->RangeMultiplier(10)->Range(100, 1000000);
BENCHMARK_TEMPLATE(BM_PushPop, DequeBytePacer)->RangeMultiplier(10)->Range(100, 100000);

// The Keller echo of a garbage burst: one-byte blocks pushed at the same time behind a full
// queue (the capped pacer drops them in O(1); the legacy one appends and re-times nothing).
void BM_EchoIntoFullQueue(benchmark::State& state) {
  lauv::bridge::BytePacer pacer(9600);
  const std::uint8_t byte = 0x5A;
  for (std::size_t i = 0; i < lauv::bridge::BytePacer::kDefaultCapacityBytes; ++i) pacer.push(&byte, 1, 0.0);
  for (auto _ : state) benchmark::DoNotOptimize(pacer.push(&byte, 1, 0.0));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EchoIntoFullQueue);

}  // namespace

BENCHMARK_MAIN();
