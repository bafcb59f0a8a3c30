// The loop thread's cost of logging one CAN frame into can.log (the logs are written off the loop):
// RunLogs::can_frame for every frame and RunLogs::flush after every 16 (a wake's or a receive
// batch's worth), timed with the calling thread's CPU clock, so the writer thread's write()
// calls (and the kernel's page-cache work) are not counted unless the loop makes them itself.
// The folder is a temporary directory under $TMPDIR (default /tmp).
// BM_LogCanFrames/1: the same with `run --pcap` (each frame also an Enhanced Packet Block).
// Run: build/bin/lauv-bench-can-log [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <time.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "can_frame.h"
#include "run_logs.h"

namespace {

constexpr int kFramesPerFlush = 16;

std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::string fresh_folder() {
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = std::string(tmp != nullptr ? tmp : "/tmp") + "/lauv-bench-can-log";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// One iteration: 16 frames (half received, half sent, as on a busy bus) and the flush.
void BM_LogCanFrames(benchmark::State& state) {
  const std::string dir = fresh_folder();
  {
    lauv::bridge::RunLogs logs(dir);
    if (state.range(0) != 0) logs.open_pcap(dir + "/run.pcapng");
    lauv::can::CanFrame frame{};
    frame.id = 0x123;
    frame.len = 8;
    for (int i = 0; i < 8; ++i) frame.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(0x11 * i);
    double stamp_s = 1700000000.0;
    std::int64_t total_ns = 0;
    for (auto _ : state) {
      const std::int64_t start_ns = thread_cpu_ns();
      for (int i = 0; i < kFramesPerFlush; ++i) {
        frame.data[0] = static_cast<std::uint8_t>(i);
        logs.can_frame(stamp_s, "vcan0", frame, (i & 1) != 0, stamp_s - 1700000000.0);
        stamp_s += 1e-4;
      }
      logs.flush();
      const std::int64_t batch_ns = thread_cpu_ns() - start_ns;
      total_ns += batch_ns;
      state.SetIterationTime(static_cast<double>(batch_ns) * 1e-9);
    }
    state.SetItemsProcessed(state.iterations() * kFramesPerFlush);
    state.counters["ns_per_frame"] = static_cast<double>(total_ns) / static_cast<double>(state.iterations() * kFramesPerFlush);
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LogCanFrames)->Arg(0)->Arg(1)->UseManualTime();

}  // namespace

BENCHMARK_MAIN();
