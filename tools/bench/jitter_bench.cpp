// Benchmarks of `lauv-hil jitter`'s capture path on an in-memory synthetic candump -l log of
// the LAUV bus (15 periodic messages at their DBC rates, 1 us jitter): parsing alone, the
// statistics alone, and both (what the command does after reading the file).
// items_per_second counts frames. Run: build/bin/lauv-bench-jitter [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "analysis/capture.h"
#include "analysis/capture_analysis.h"
#include "candump.h"
#include "dbc.h"

namespace {

using namespace lauv::bridge::analysis;

const lauv::can::Database& lauv_dbc() {
  static const lauv::can::Database db = lauv::can::Database::load_file(LAUV_SOURCE_DIR "/can-defs/lauv.dbc");
  return db;
}

// About `frames` lines: every periodic non-OBC message of the DBC at its cycle time, in time order.
std::string synthetic_log(std::size_t frames) {
  struct Source {
    lauv::can::CanFrame frame;
    long long period_us;
    long long next_us;
  };
  std::vector<Source> sources;
  for (const auto& m : lauv_dbc().messages()) {
    if (m.cycle_time_ms && *m.cycle_time_ms > 0 && m.transmitter != "OBC") {
      lauv::can::CanFrame frame{.id = m.id, .len = 8, .extended = m.extended, .remote = false, .data = {0x00, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77}};
      sources.push_back({frame, static_cast<long long>(*m.cycle_time_ms) * 1000, 0});
    }
  }
  std::string text;
  text.reserve(frames * 42);
  const long long t0_us = 1702450000000000;
  for (std::size_t n = 0; n < frames; ++n) {
    Source* next = &sources.front();
    for (auto& s : sources) {
      if (s.next_us < next->next_us) next = &s;
    }
    const long long jitter_us = static_cast<long long>(n % 3) - 1;
    const long long t_us = t0_us + next->next_us + jitter_us;
    lauv::can::append_candump_line(t_us, "vcan0", next->frame, 0, text);
    text += '\n';
    next->next_us += next->period_us;
  }
  return text;
}

const std::string& million_frame_log() {
  static const std::string log = synthetic_log(1'000'000);
  return log;
}

void BM_ParseCapture(benchmark::State& state) {
  const std::string& log = million_frame_log();
  std::size_t frames = 0;
  for (auto _ : state) {
    Capture c = parse_capture(log, "bench.log");
    frames += c.frames.size();
    benchmark::DoNotOptimize(c.frames.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * log.size()));
}
BENCHMARK(BM_ParseCapture)->Unit(benchmark::kMillisecond);

void BM_AnalyzeCapture(benchmark::State& state) {
  const Capture parsed = parse_capture(million_frame_log(), "bench.log");
  std::size_t frames = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Capture copy = parsed;
    state.ResumeTiming();
    const CaptureReport r = analyze_capture(std::move(copy), &lauv_dbc(), AnalysisOptions{});
    frames += r.frames;
    benchmark::DoNotOptimize(r.messages.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
}
BENCHMARK(BM_AnalyzeCapture)->Unit(benchmark::kMillisecond);

void BM_ParseAndAnalyzeCapture(benchmark::State& state) {
  const std::string& log = million_frame_log();
  std::size_t frames = 0;
  for (auto _ : state) {
    const CaptureReport r = analyze_capture(parse_capture(log, "bench.log"), &lauv_dbc(), AnalysisOptions{});
    frames += r.frames;
    benchmark::DoNotOptimize(r.messages.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
}
BENCHMARK(BM_ParseAndAnalyzeCapture)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
