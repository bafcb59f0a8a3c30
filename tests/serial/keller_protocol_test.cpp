// Keller bus twin: every keller.md test vector byte for byte, echo, fragmentation, framing
// errors and resynchronisation, addresses, exceptions, power cycles and port reopens.
#include <gtest/gtest.h>

#include <cmath>

#include "keller_ahrs_harness.h"
#include "keller_ahrs_params.h"
#include "keller_crc.h"
#include "keller_dune_parser.h"
#include "keller_twin.h"
#include "random.h"

namespace lauv::test {
namespace {

const Bytes kF48 = hex("FA 30 04 43");
const Bytes kF69 = hex("FA 45 E3 82");
const Bytes kF73P1 = hex("FA 49 01 A1 A7");
const Bytes kF73Tob1 = hex("FA 49 04 A2 67");
const Bytes kF95Zero = hex("FA 5F 00 01 68");

constexpr double kDunePaPerMetre = 1025.0 * 9.80665;

struct KellerBench {
  SerialWorld world;
  RecordingSink sink;
  shim::KellerTwin twin;
  explicit KellerBench(shim::KellerParams params = {}, sim::DepthSensorParams sensor = {}, double surface_degC = 15.5)
      : world(with_temperature(surface_degC)), twin(params, sensor, world.environment, 7, &sink) {
    connect(twin, world, sink);
  }
  static SerialWorld with_temperature(double degC) {
    SerialWorld w;
    w.environment.surface_temperature_degC = degC;
    w.environment.temperature_gradient_degC_per_m = 0.0;
    return w;
  }
  Bytes send(const Bytes& request, double t_s) { return exchange(twin, world, sink, request, t_s); }
  // DUNE's start-up: F48 then F69.
  void start(double t_s) {
    send(kF48, t_s);
    send(kF69, t_s + 0.1);
  }
};

// Reference bitwise CRC, independent of the table.
std::uint16_t bitwise_crc(const Bytes& b) {
  unsigned crc = 0xFFFF;
  for (const auto byte : b) {
    crc ^= byte;
    for (int i = 0; i < 8; ++i) crc = (crc & 1u) != 0 ? (crc >> 1) ^ 0xA001u : crc >> 1;
  }
  return static_cast<std::uint16_t>(crc);
}

TEST(KellerParams, DeclaredWithDefaultsInRange) {
  shim::KellerParams p;
  ParamChecker checker;
  p.visit(checker);
  EXPECT_EQ(checker.keys.size(), 9u);
  EXPECT_TRUE(checker.keys.count("local_echo"));
  EXPECT_TRUE(p.local_echo);  // lctr-a6xx / lauv-xplore-1: Local Echo = 1
  EXPECT_TRUE(checker.keys.count("reply_latency_s"));
  EXPECT_LE(p.reply_latency_s, 0.05);
}

TEST(KellerCrc, ModbusCheckValueAndKellersOwnFrames) {
  const std::string check = "123456789";
  EXPECT_EQ(shim::keller_crc16(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0x4B37);
  sim::Random random(3);
  for (int n = 0; n < 200; ++n) {
    Bytes b(static_cast<std::size_t>(n % 17));
    for (auto& byte : b) byte = static_cast<std::uint8_t>(random.next_u64());
    EXPECT_EQ(shim::keller_crc16(b.data(), b.size()), bitwise_crc(b));
  }
  // "250 48 4 67" and "250 73 1 161 167" from Keller's document; DUNE's other requests.
  EXPECT_EQ(shim::keller_request(250, 48), kF48);
  EXPECT_EQ(shim::keller_request(250, 73, {1}), kF73P1);
  EXPECT_EQ(shim::keller_request(250, 73, {1}), hex("FA 49 01 A1 A7"));
  EXPECT_EQ(shim::keller_request(250, 69), kF69);
  EXPECT_EQ(shim::keller_request(250, 73, {4}), kF73Tob1);
  EXPECT_EQ(shim::keller_request(250, 95, {0}), kF95Zero);
  EXPECT_TRUE(shim::keller_crc_ok(kF73P1.data(), kF73P1.size()));
  EXPECT_FALSE(shim::keller_crc_ok(hex("FA 49 01 A7 A1").data(), 5));  // CRC is high byte first
}

TEST(KellerFrames, ReplyBuildersGiveTheSpecVectors) {
  EXPECT_EQ(shim::keller_f48_reply(250, false), hex("FA 30 05 14 0A 14 0A 00 19 8A"));
  EXPECT_EQ(shim::keller_f48_reply(250, true), hex("FA 30 05 14 0A 14 0A 01 D9 4B"));
  EXPECT_EQ(shim::keller_f69_reply(250, 123456), hex("FA 45 00 01 E2 40 1E C1"));
  EXPECT_EQ(shim::keller_f73_reply(250, 0.0f), hex("FA 49 00 00 00 00 00 56 4F"));
  EXPECT_EQ(shim::keller_f73_reply(250, 0.5f), hex("FA 49 3F 00 00 00 00 53 5B"));
  EXPECT_EQ(shim::keller_f73_reply(250, 1.01325f), hex("FA 49 3F 81 B2 2D 00 18 CE"));
  EXPECT_EQ(shim::keller_f73_reply(250, 2.0112f), hex("FA 49 40 00 B7 80 00 7F 9F"));
  EXPECT_EQ(shim::keller_f73_reply(250, 15.5f), hex("FA 49 41 78 00 00 00 F9 6B"));
  EXPECT_EQ(shim::keller_f95_reply(250), hex("FA 5F 00 01 68"));
  EXPECT_EQ(shim::keller_exception_reply(250, 73, shim::KellerException::kNotInitialised), hex("FA C9 20 79 06"));
  EXPECT_EQ(shim::keller_exception_reply(250, 73, shim::KellerException::kInvalidParameter), hex("FA C9 02 60 86"));
}

TEST(KellerDuneParser, ReproducesTheSpecsNegativeChecks) {
  // The replica of DUNE's parser the other tests judge the twin with.
  const Bytes good = hex("FA 49 3F 00 00 00 00 53 5B");
  ASSERT_TRUE(dune_accepts(concat({kF73P1, good}), kF73P1));
  EXPECT_FLOAT_EQ(be_float(good, 2), 0.5f);
  EXPECT_NEAR(dune_depth_m(0.5f), 4.9742, 1e-4);
  EXPECT_FALSE(dune_accepts(concat({kF73P1, hex("FA 49 3F 81 B2 2D 00 18 CF")}), kF73P1));  // CRC error
  EXPECT_FALSE(dune_parse_keller_reply(hex("FA 5F 01 68")).has_value());               // F95 without its data: timeout
  EXPECT_FALSE(dune_accepts(good, kF73P1));                                            // no echo while Echo = 1
}

TEST(KellerTwin, EverySpecVectorExchangeByteForByte) {
  KellerBench k;  // noise-free cell at the surface, water at 15.5 degC
  // Before the first F48: exception 32 (DUNE then re-runs F48 + F69).
  EXPECT_EQ(k.send(kF73P1, 0.5), concat({kF73P1, hex("FA C9 20 79 06")}));
  EXPECT_EQ(k.send(kF48, 1.0), concat({kF48, hex("FA 30 05 14 0A 14 0A 00 19 8A")}));
  EXPECT_TRUE(k.twin.initialised());
  EXPECT_EQ(k.send(kF48, 1.1), concat({kF48, hex("FA 30 05 14 0A 14 0A 01 D9 4B")}));
  EXPECT_EQ(k.send(kF69, 1.2), concat({kF69, hex("FA 45 00 01 E2 40 1E C1")}));
  // Unzeroed absolute sensor at the surface: the air's 1.01325 bar, i.e. 10.080 m for DUNE.
  EXPECT_EQ(k.send(kF73P1, 1.3), concat({kF73P1, hex("FA 49 3F 81 B2 2D 00 18 CE")}));
  EXPECT_EQ(k.send(kF73Tob1, 1.31), concat({kF73Tob1, hex("FA 49 41 78 00 00 00 F9 6B")}));
  // 2.0112 bar absolute (20.008 m for DUNE before zeroing).
  k.world.truth.position_ned_m.z() = (2.0112e5 - 101325.0) / kDunePaPerMetre;
  EXPECT_EQ(k.send(kF73P1, 1.4), concat({kF73P1, hex("FA 49 40 00 B7 80 00 7F 9F")}));
  // At the surface again: F95 CMD 0, then P1 reads 0.0.
  k.world.truth.position_ned_m.z() = 0.0;
  EXPECT_EQ(k.send(kF95Zero, 1.5), concat({kF95Zero, hex("FA 5F 00 01 68")}));
  EXPECT_EQ(k.send(kF73P1, 1.6), concat({kF73P1, hex("FA 49 00 00 00 00 00 56 4F")}));
  // 0.5 bar of water: 4.9742 m.
  k.world.truth.position_ned_m.z() = 0.5e5 / kDunePaPerMetre;
  EXPECT_EQ(k.send(kF73P1, 1.7), concat({kF73P1, hex("FA 49 3F 00 00 00 00 53 5B")}));
  // Exception 2: a channel the device does not have.
  const Bytes ch6 = shim::keller_request(250, 73, {6});
  EXPECT_EQ(k.send(ch6, 1.8), concat({ch6, hex("FA C9 02 60 86")}));
}

TEST(KellerTwin, EchoFirstAtOnceThenTheReplyAfterTheLatency) {
  KellerBench k;
  const auto writes = exchange_writes(k.twin, k.world, k.sink, kF48, 2.0);
  ASSERT_EQ(writes.size(), 2u);
  EXPECT_EQ(writes[0].bytes, kF48);
  EXPECT_DOUBLE_EQ(writes[0].t_s, 2.0);
  EXPECT_EQ(writes[1].bytes, hex("FA 30 05 14 0A 14 0A 00 19 8A"));
  EXPECT_NEAR(writes[1].t_s, 2.003, 1e-12);
  EXPECT_EQ(k.twin.counters().bytes_in, 4u);
  EXPECT_EQ(k.twin.counters().bytes_out, 14u);
  EXPECT_EQ(k.twin.counters().requests, 1u);

  shim::KellerParams slow;
  slow.reply_latency_s = 0.02;
  KellerBench s(slow);
  const auto w2 = exchange_writes(s.twin, s.world, s.sink, kF48, 2.0);
  ASSERT_EQ(w2.size(), 2u);
  EXPECT_NEAR(w2[1].t_s, 2.02, 1e-12);
}

TEST(KellerTwin, EchoOffSendsOnlyTheReply) {
  shim::KellerParams p;
  p.local_echo = false;
  KellerBench k(p);
  EXPECT_EQ(k.send(kF48, 1.0), hex("FA 30 05 14 0A 14 0A 00 19 8A"));
  EXPECT_EQ(k.send(kF69, 1.1), hex("FA 45 00 01 E2 40 1E C1"));
  EXPECT_TRUE(dune_accepts(k.send(kF73P1, 1.2), kF73P1, false));
  EXPECT_TRUE(dune_accepts(k.send(kF95Zero, 1.3), kF95Zero, false));
  // A corrupted request: with echo off, nothing at all comes back.
  EXPECT_TRUE(k.send(hex("FA 49 01 A1 A6"), 1.4).empty());
}

TEST(KellerTwin, OneByteAtATimeAcrossSteps) {
  KellerBench k;
  auto w = k.world.view();
  for (std::size_t i = 0; i < kF48.size(); ++i) k.twin.receive(&kF48[i], 1, 1.0 + 0.01 * static_cast<double>(i), w);
  run(k.twin, k.world, k.sink, 1.0, 1.1);
  ASSERT_EQ(k.sink.writes.size(), 5u);  // 4 one-byte echoes, then the reply
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(k.sink.writes[i].bytes, Bytes{kF48[i]});
  EXPECT_EQ(k.sink.writes[4].bytes, hex("FA 30 05 14 0A 14 0A 00 19 8A"));
  EXPECT_NEAR(k.sink.writes[4].t_s, 1.033, 1e-9);  // after the last byte
  // Also within one step, byte by byte.
  k.sink.clear();
  for (const auto b : kF73P1) k.twin.receive(&b, 1, 1.2, w);
  run(k.twin, k.world, k.sink, 1.2, 1.25);
  EXPECT_TRUE(dune_accepts(k.sink.all(), kF73P1));
}

TEST(KellerTwin, ManyRequestsInOneWriteAreAnsweredInOrder) {
  KellerBench k;
  const Bytes burst = concat({concat({concat({kF48, kF69}), kF73P1}), kF73Tob1});
  const Bytes wire = k.send(burst, 1.0);
  const Bytes replies = concat({concat({concat({shim::keller_f48_reply(250, false), shim::keller_f69_reply(250, 123456)}),
                                shim::keller_f73_reply(250, 1.01325f)}),
                            shim::keller_f73_reply(250, 15.5f)});
  EXPECT_EQ(wire, concat({burst, replies}));
  EXPECT_EQ(k.twin.counters().requests, 4u);
}

TEST(KellerTwin, CorruptedAndTruncatedRequestsAreNotAnswered) {
  KellerBench k;
  k.start(1.0);
  // The last byte changed: a CRC error, no reply (DUNE's sample is skipped).
  const Bytes bad = hex("FA 49 01 A1 A6");
  EXPECT_EQ(k.send(bad, 2.0), bad);
  EXPECT_EQ(k.twin.counters().bad_requests, 1u);
  // A truncated request: still no reply after the line goes quiet.
  const Bytes cut = hex("FA 49 01 A1");
  EXPECT_EQ(exchange(k.twin, k.world, k.sink, cut, 3.0, 0.5), cut);
  EXPECT_EQ(k.twin.counters().bad_requests, 2u);
  // The next good request is answered normally.
  EXPECT_TRUE(dune_accepts(k.send(kF73P1, 4.0), kF73P1));
}

TEST(KellerTwin, ResynchronisesAfterGarbage) {
  KellerBench k;
  k.start(1.0);
  // Noise, a stale half frame and a good request in one write: exactly one reply.
  const Bytes noisy = concat({hex("00 13 37 FA FA 49"), kF73P1});
  const Bytes wire = k.send(noisy, 2.0);
  EXPECT_EQ(wire, concat({noisy, shim::keller_f73_reply(250, 1.01325f)}));
  EXPECT_GE(k.twin.counters().discarded_bytes, 6u);
  // A stale partial frame from an earlier write is overtaken by the next full request.
  const Bytes half = hex("FA 49");
  auto w = k.world.view();
  k.twin.receive(half.data(), half.size(), 3.0, w);
  EXPECT_EQ(k.send(kF73Tob1, 3.0), concat({concat({half, kF73Tob1}), shim::keller_f73_reply(250, 15.5f)}));
  EXPECT_EQ(k.send(kF73P1, 3.1), concat({kF73P1, shim::keller_f73_reply(250, 1.01325f)}));
}

TEST(KellerTwin, ABigBurstOfNoiseIsDroppedQuickly) {
  shim::KellerParams p;
  p.local_echo = false;
  KellerBench k(p);
  k.start(1.0);
  sim::Random random(2);
  Bytes noise(64 * 1024);
  for (auto& b : noise) b = random.uniform() < 0.5 ? 0xFA : static_cast<std::uint8_t>(random.next_u64());
  auto w = k.world.view();
  k.twin.receive(noise.data(), noise.size(), 2.0, w);
  run(k.twin, k.world, k.sink, 2.0, 2.2);
  for (std::size_t at = 0; at < k.sink.all().size();) {  // whatever noise happened to form a frame
    const auto reply = dune_parse_keller_reply(k.sink.all(), at);
    ASSERT_TRUE(reply && reply->crc_ok);
    at += reply->length;
  }
  EXPECT_EQ(k.send(kF73P1, 3.0), shim::keller_f73_reply(250, 1.01325f));
}

TEST(KellerTwin, AnswersItsOwnAddressAnd250Only) {
  shim::KellerParams p;
  p.bus_address = 42;
  KellerBench k(p);
  const Bytes own = shim::keller_request(42, 48);
  EXPECT_EQ(k.send(own, 1.0), concat({own, shim::keller_f48_reply(42, false)}));
  EXPECT_EQ(k.send(kF48, 1.1), concat({kF48, shim::keller_f48_reply(250, true)}));  // reply byte 0 is 250
  const Bytes other = shim::keller_request(7, 73, {1});
  EXPECT_EQ(k.send(other, 1.2), other);  // someone else's frame: echo only
  EXPECT_EQ(k.twin.counters().bad_requests, 0u);
}

TEST(KellerTwin, ExceptionsForWrongLengthUnknownFunctionAndParameters) {
  KellerBench k;
  k.start(1.0);
  // F73 with two data bytes: wrong message length (3).
  const Bytes long73 = shim::keller_request(250, 73, {1, 0});
  EXPECT_EQ(k.send(long73, 2.0), concat({long73, shim::keller_exception_reply(250, 73, shim::KellerException::kWrongLength)}));
  // F48 with a data byte: wrong length too, answered once the line is quiet.
  const Bytes long48 = shim::keller_request(250, 48, {0});
  const auto w48 = exchange_writes(k.twin, k.world, k.sink, long48, 3.0, 0.1);
  ASSERT_EQ(w48.size(), 2u);
  EXPECT_EQ(w48[1].bytes, shim::keller_exception_reply(250, 48, shim::KellerException::kWrongLength));
  EXPECT_GE(w48[1].t_s, 3.0 + 0.03);
  // A function the device does not implement (F30, read coefficient): code 1.
  const Bytes f30 = shim::keller_request(250, 30, {64});
  EXPECT_EQ(exchange(k.twin, k.world, k.sink, f30, 4.0, 0.1),
            concat({f30, shim::keller_exception_reply(250, 30, shim::KellerException::kNotImplemented)}));
  // F95 with an unknown command: code 2; the zero is untouched.
  const Bytes f95 = shim::keller_request(250, 95, {4});
  EXPECT_EQ(k.send(f95, 5.0), concat({f95, shim::keller_exception_reply(250, 95, shim::KellerException::kInvalidParameter)}));
  EXPECT_EQ(k.twin.p1_zero_Pa(), 0.0);
  EXPECT_EQ(k.twin.counters().bad_requests, 4u);
  EXPECT_TRUE(k.sink.has_event("exception"));
  // Every exception frame has the length DUNE expects.
  EXPECT_TRUE(dune_accepts(concat({f95, shim::keller_exception_reply(250, 95, shim::KellerException::kInvalidParameter)}), f95));
}

TEST(KellerTwin, PowerCycleNeedsF48AgainAndStartsAtStatZero) {
  KellerBench k;
  k.start(1.0);
  EXPECT_TRUE(dune_accepts(k.send(kF73P1, 1.3), kF73P1));
  k.twin.reset(2.0);
  EXPECT_FALSE(k.twin.initialised());
  EXPECT_TRUE(k.sink.has_event("power_cycle"));
  // Silent while it boots (the echo is the transceiver's and still comes back).
  EXPECT_EQ(k.send(kF73P1, 2.05), kF73P1);
  // Then exception 32 until F48, which DUNE answers with F48 + F69.
  EXPECT_EQ(k.send(kF73P1, 2.5), concat({kF73P1, hex("FA C9 20 79 06")}));
  EXPECT_EQ(k.send(kF69, 2.6), concat({kF69, shim::keller_exception_reply(250, 69, shim::KellerException::kNotInitialised)}));
  EXPECT_EQ(k.send(kF48, 2.7), concat({kF48, hex("FA 30 05 14 0A 14 0A 00 19 8A")}));  // STAT 0: first since power-on
  EXPECT_EQ(k.send(kF69, 2.8), concat({kF69, hex("FA 45 00 01 E2 40 1E C1")}));
}

TEST(KellerTwin, PortReopenKeepsTheDeviceStateAndDropsBytesInFlight) {
  KellerBench k;
  k.start(1.0);
  // DUNE restarts mid-request: the half frame and the unsent reply vanish with the old port.
  auto w = k.world.view();
  k.twin.receive(kF73P1.data(), 3, 2.0, w);
  k.twin.on_port_reopened(2.001);
  k.sink.clear();
  run(k.twin, k.world, k.sink, 2.0, 2.1);
  EXPECT_TRUE(k.sink.writes.empty());
  k.twin.receive(kF48.data(), kF48.size(), 3.0, w);
  k.twin.on_port_reopened(3.001);  // before the reply was sent
  run(k.twin, k.world, k.sink, 3.0, 3.1);
  EXPECT_TRUE(k.sink.writes.empty());
  // Still initialised: F48 says STAT 1, F73 answers.
  EXPECT_EQ(k.send(kF48, 4.0), concat({kF48, shim::keller_f48_reply(250, true)}));
  EXPECT_TRUE(dune_accepts(k.send(kF73P1, 4.1), kF73P1));
}

TEST(KellerTwin, UnreadableAtTheWrongBaud) {
  KellerBench k;
  k.twin.on_baud_changed(115200, 1.0);
  EXPECT_EQ(k.send(kF48, 1.1), kF48);  // echo only
  k.twin.on_baud_changed(9600, 1.2);
  EXPECT_TRUE(dune_accepts(k.send(kF48, 1.3), kF48));
  EXPECT_EQ(k.twin.default_baud(), 9600);
}

TEST(KellerTwin, BridgeOrderReceiveThenAdvanceTheNextStep) {
  // The bridge hands in bytes at the step's start and advances after the physics step:
  // overdue output still goes out, echo before reply.
  KellerBench k;
  auto w = k.world.view();
  k.twin.receive(kF48.data(), kF48.size(), 1.0, w);
  run(k.twin, k.world, k.sink, 1.01, 1.02);
  EXPECT_EQ(k.sink.all(), concat({kF48, shim::keller_f48_reply(250, false)}));
}

TEST(KellerTwin, NeverAMalformedReplyWhateverComesIn) {
  // Random noise between DUNE's requests, in random fragments: every byte the twin sends
  // (echo off) parses as one whole frame after another with a good CRC.
  shim::KellerParams p;
  p.local_echo = false;
  KellerBench k(p);
  sim::Random random(11);
  const std::vector<Bytes> requests = {kF48, kF69, kF73P1, kF73Tob1, kF95Zero};
  Bytes stream;
  std::size_t good = 0;
  for (int i = 0; i < 400; ++i) {
    if (random.uniform() < 0.3) {
      const auto n = 1 + random.next_u64() % 6;
      for (std::uint64_t j = 0; j < n; ++j) stream.push_back(static_cast<std::uint8_t>(random.next_u64()));
    }
    const Bytes& r = requests[random.next_u64() % requests.size()];
    stream.insert(stream.end(), r.begin(), r.end());
  }
  auto w = k.world.view();
  double t = 1.0;
  for (std::size_t at = 0; at < stream.size();) {
    const std::size_t n = std::min<std::size_t>(stream.size() - at, 1 + random.next_u64() % 12);
    k.twin.receive(stream.data() + at, n, t, w);
    run(k.twin, k.world, k.sink, t, t + 0.01);
    at += n;
    t += 0.01;
  }
  run(k.twin, k.world, k.sink, t, t + 0.2);
  const Bytes out = k.sink.all();
  for (std::size_t at = 0; at < out.size();) {
    const auto reply = dune_parse_keller_reply(out, at);
    ASSERT_TRUE(reply.has_value()) << "partial frame at " << at;
    ASSERT_TRUE(reply->crc_ok) << "bad frame at " << at;
    at += reply->length;
    ++good;
  }
  EXPECT_GT(good, 300u);
  EXPECT_GT(k.twin.counters().discarded_bytes, 0u);
}

}  // namespace
}  // namespace lauv::test

namespace lauv::test {
namespace {

TEST(KellerTwin, ErrorReplyFaultAnswersEveryRequestWithTheException) {
  KellerBench k;
  EXPECT_EQ(k.send(kF48, 1.0), concat({kF48, hex("FA 30 05 14 0A 14 0A 00 19 8A")}));
  ASSERT_TRUE(k.twin.set_error_reply(-1));  // the usual one: code 2, DUNE drops the sample
  EXPECT_EQ(k.send(kF73P1, 1.1), concat({kF73P1, hex("FA C9 02 60 86")}));  // keller.md's vector
  ASSERT_TRUE(k.twin.set_error_reply(32));
  EXPECT_EQ(k.send(kF73P1, 1.2), concat({kF73P1, hex("FA C9 20 79 06")}));
  EXPECT_FALSE(k.twin.set_error_reply(200));
  ASSERT_TRUE(k.twin.set_error_reply(std::nullopt));
  EXPECT_EQ(k.send(kF73Tob1, 1.3), concat({kF73Tob1, hex("FA 49 41 78 00 00 00 F9 6B")}));
}

}  // namespace
}  // namespace lauv::test
