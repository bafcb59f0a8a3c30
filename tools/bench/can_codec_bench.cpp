// Benchmarks of the CAN codec on lauv.dbc: one signal, every signal of AHRS_Euler, encoding
// and sealing a frame, and decoding a mixed stream of frames by ID lookup (as the candump
// decoder and the bridge do). items_per_second counts signals (frames for encode+seal).
// Run: build/bin/lauv-bench-can-codec [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <vector>

#include "dbc.h"
#include "e2e.h"

namespace {

using lauv::can::CanFrame;
using lauv::can::Database;
using lauv::can::MessageDef;

const Database& lauv_dbc() {
  static const Database db = Database::load_file(LAUV_SOURCE_DIR "/can-defs/lauv.dbc");
  return db;
}

// A Motorola twin of AHRS_Euler (same names, big-endian, crossing bytes).
const Database& motorola_dbc() {
  static const Database db = Database::parse(R"(
BO_ 32 AHRS_Euler: 8 AHRS
 SG_ Roll : 7|16@0- (0.0001,0) [-3.1416|3.1416] "rad" OBC
 SG_ Pitch : 23|16@0- (0.0001,0) [-1.5708|1.5708] "rad" OBC
 SG_ Yaw : 39|16@0- (0.0001,0) [-3.1416|3.1416] "rad" OBC
 SG_ Counter : 55|4@0+ (1,0) [0|15] "" OBC
 SG_ Crc : 63|8@0+ (1,0) [0|255] "" OBC
)",
                                             "motorola.dbc");
  return db;
}

CanFrame euler_frame(const MessageDef& m) {
  CanFrame frame = lauv::can::make_frame(m);
  lauv::can::encode(m.signal("Roll"), 0.0123, frame.data.data());
  lauv::can::encode(m.signal("Pitch"), -0.0871, frame.data.data());
  lauv::can::encode(m.signal("Yaw"), 0.7854, frame.data.data());
  lauv::can::seal(m, frame, 5);
  return frame;
}

void decode_one_signal(benchmark::State& state, const Database& db) {
  const MessageDef& m = db.message("AHRS_Euler");
  const auto& pitch = m.signal("Pitch");
  CanFrame frame = euler_frame(m);
  for (auto _ : state) {
    benchmark::DoNotOptimize(frame.data);
    benchmark::DoNotOptimize(lauv::can::decode(pitch, frame.data.data()));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_DecodeOneSignalIntel(benchmark::State& state) { decode_one_signal(state, lauv_dbc()); }
BENCHMARK(BM_DecodeOneSignalIntel);

void BM_DecodeOneSignalMotorola(benchmark::State& state) { decode_one_signal(state, motorola_dbc()); }
BENCHMARK(BM_DecodeOneSignalMotorola);

void BM_DecodeAhrsEulerAllSignals(benchmark::State& state) {
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  CanFrame frame = euler_frame(m);
  double sum = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(frame.data);
    for (const auto& s : m.signals) sum += lauv::can::decode(s, frame.data.data());
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * m.signals.size()));
}
BENCHMARK(BM_DecodeAhrsEulerAllSignals);

void BM_EncodeAndSealAhrsEuler(benchmark::State& state) {
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  const auto& roll = m.signal("Roll");
  const auto& pitch = m.signal("Pitch");
  const auto& yaw = m.signal("Yaw");
  std::uint8_t counter = 0;
  for (auto _ : state) {
    CanFrame frame = lauv::can::make_frame(m);
    lauv::can::encode(roll, 0.0123, frame.data.data());
    lauv::can::encode(pitch, -0.0871, frame.data.data());
    lauv::can::encode(yaw, 0.7854, frame.data.data());
    lauv::can::seal(m, frame, counter++);
    benchmark::DoNotOptimize(frame);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_EncodeAndSealAhrsEuler);

void BM_E2eCheck(benchmark::State& state) {
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  std::vector<CanFrame> frames;
  for (std::uint8_t c = 0; c < 16; ++c) {
    frames.push_back(euler_frame(m));
    lauv::can::seal(m, frames.back(), c);
  }
  lauv::can::E2eReceiver receiver;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(receiver.check(m, frames[i]));
    i = (i + 1) % frames.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_E2eCheck);

// One frame of every message, in turn: look the ID up, decode all its signals.
void BM_DecodeFrameById(benchmark::State& state) {
  const Database& db = lauv_dbc();
  std::vector<CanFrame> frames;
  for (const auto& m : db.messages()) {
    CanFrame frame = lauv::can::make_frame(m);
    for (std::size_t b = 0; b < frame.data.size(); ++b) frame.data[b] = static_cast<std::uint8_t>(0x11 * (b + 1) + m.id);
    frames.push_back(frame);
  }
  std::size_t i = 0;
  std::int64_t signals = 0;
  double sum = 0;
  for (auto _ : state) {
    const CanFrame& frame = frames[i];
    const MessageDef* m = db.find_message(frame.id, frame.extended);
    for (const auto& s : m->signals) sum += lauv::can::decode(s, frame.data.data());
    signals += static_cast<std::int64_t>(m->signals.size());
    benchmark::DoNotOptimize(sum);
    i = (i + 1) % frames.size();
  }
  state.SetItemsProcessed(signals);
  state.counters["frames_per_second"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodeFrameById);

}  // namespace

BENCHMARK_MAIN();
