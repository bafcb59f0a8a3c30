// LUCL framing: checksum, encoder, the device-side parser, and the shared device layer's
// reaction to garbage, bad checksums, fragmentation and reopened ports.
#include <gtest/gtest.h>

#include "broom_twin.h"
#include "lucl.h"
#include "lucl_test_harness.h"
#include "random.h"
#include "scrtv4_twin.h"

namespace lauv::test::lucl_test {
namespace {

using shim::lucl::FrameParser;
using Result = FrameParser::Result;

std::vector<Result> push_all(FrameParser& p, const Bytes& bytes) {
  std::vector<Result> out;
  for (auto b : bytes) out.push_back(p.push(b));
  return out;
}

TEST(LuclChecksum, WorkedExampleOfTheSpec) {
  // scrtv4.md: 2A^02 = 28; 28^0C = 24; 24^00 = 24; 24|80 = A4.
  const Bytes head = hex("2A 02 0C 00");
  EXPECT_EQ(shim::lucl::checksum(head.data(), head.size()), 0xA4);
}

TEST(LuclEncoder, ReproducesTheSpecFrames) {
  using shim::lucl::encode_frame;
  EXPECT_EQ(shim::lucl::error_frame(0xE1), hex("2A 01 E1 CA"));
  EXPECT_EQ(shim::lucl::error_frame(0xE5), hex("2A 01 E5 CE"));
  EXPECT_EQ(shim::lucl::error_frame(0xE0), hex("2A 01 E0 CB"));
  EXPECT_EQ(encode_frame(0x00), hex("2A 01 00 AB"));
  EXPECT_EQ(encode_frame(0xFF), hex("2A 01 FF D4"));
  const Bytes version = {1, 2, 0};
  EXPECT_EQ(encode_frame(0x00, version), hex("2A 04 00 01 02 00 AD"));
  const Bytes general = {0x00, 0x1E, 0x55, 0x4B, 0x64, 0x32};
  EXPECT_EQ(encode_frame(0x03, general), hex("2A 07 03 00 1E 55 4B 64 32 F8"));
  const Bytes fuses = {0x00};
  EXPECT_EQ(encode_frame(0x0C, fuses), hex("2A 02 0C 00 A4"));
  const Bytes servo = {0x02, 0xA3};
  EXPECT_EQ(encode_frame(0x09, servo), hex("2A 03 09 02 A3 81"));
}

TEST(LuclEncoder, NeverBuildsAnOversizedFrame) {
  const Bytes largest(126, 0x55), too_large(127, 0x55);
  const auto ok = shim::lucl::encode_frame(0x0D, largest);
  ASSERT_EQ(ok.size(), 130u);
  EXPECT_EQ(ok[1], 127);
  EXPECT_TRUE(shim::lucl::encode_frame(0x0D, too_large).empty());
}

TEST(LuclParser, ByteAtATime) {
  FrameParser p;
  const auto r = push_all(p, hex("2A 04 00 01 02 00 AD"));
  for (std::size_t i = 0; i + 1 < r.size(); ++i) EXPECT_EQ(r[i], Result::kPending) << i;
  EXPECT_EQ(r.back(), Result::kFrame);
  EXPECT_EQ(p.frame().cmd, 0x00);
  EXPECT_EQ(p.frame().payload, (Bytes{1, 2, 0}));
  EXPECT_EQ(p.partial_bytes(), 0u);
}

TEST(LuclParser, SyncBytesInsideThePayloadAreData) {
  const Bytes payload = {0x2A, 0x2A, 0x01, 0x2A, 0x07, 0x2A};
  const Bytes frame = shim::lucl::encode_frame(0x03, payload);
  FrameParser p;
  const auto r = push_all(p, frame);
  EXPECT_EQ(std::count(r.begin(), r.end(), Result::kFrame), 1);
  EXPECT_EQ(r.back(), Result::kFrame);
  EXPECT_EQ(p.frame().payload, payload);
}

TEST(LuclParser, GarbageBeforeAFrameIsStrayThenTheFrameParses) {
  FrameParser p;
  const auto r = push_all(p, concat({hex("00 FF 13 AB"), hex("2A 01 0C A7")}));
  EXPECT_EQ(std::count(r.begin(), r.end(), Result::kStrayByte), 4);
  EXPECT_EQ(r.back(), Result::kFrame);
  EXPECT_EQ(p.frame().cmd, 0x0C);
}

TEST(LuclParser, BadChecksumDropsTheFrameAndReturnsToIdle) {
  FrameParser p;
  auto r = push_all(p, hex("2A 02 0C 00 A5"));
  EXPECT_EQ(r.back(), Result::kBadChecksum);
  EXPECT_EQ(p.partial_bytes(), 0u);
  r = push_all(p, hex("2A 02 0C 00 A4"));
  EXPECT_EQ(r.back(), Result::kFrame);
}

TEST(LuclParser, SizeZeroOrTooLargeMeansTheSyncWasNoise) {
  FrameParser p(16);
  EXPECT_EQ(push_all(p, hex("2A 00")).back(), Result::kSizeZero);
  EXPECT_EQ(p.partial_bytes(), 0u);
  EXPECT_EQ(push_all(p, hex("2A 11")).back(), Result::kSizeTooLarge);
  EXPECT_EQ(push_all(p, hex("2A 01 0C A7")).back(), Result::kFrame);
  FrameParser full;
  EXPECT_EQ(push_all(full, hex("2A 80")).back(), Result::kSizeTooLarge);
}

TEST(LuclParser, TwoFramesBackToBack) {
  FrameParser p;
  const auto r = push_all(p, hex("2A 02 01 00 A9 2A 01 0C A7"));
  EXPECT_EQ(r[4], Result::kFrame);
  EXPECT_EQ(r[8], Result::kFrame);
  EXPECT_EQ(p.frame().cmd, 0x0C);
}

// ---- The shared device layer, seen through both twins -------------------------------

struct BroomBench {
  shim::BroomParams params;
  RecordingSink events;
  shim::BroomTwin twin{params, &events};
  Bench bench{twin, lucl_world()};
};

shim::Scrtv4Params quiet_scrtv4_params() {
  shim::Scrtv4Params p;
  p.current_noise_mA = 0;
  p.state_timer_jitter_s = 0;
  return p;
}

struct ScrtBench {
  shim::Scrtv4Params params = quiet_scrtv4_params();
  RecordingSink events;
  shim::Scrtv4Twin twin{params, 7, &events};
  Bench bench{twin, lucl_world()};
};

TEST(LuclDevice, EveryStrayByteGetsALostSyncReport) {
  BroomBench b;
  const Bytes out = b.bench.exchange(hex("00 13 FF"));
  EXPECT_EQ(out, concat({hex("2A 01 E1 CA"), hex("2A 01 E1 CA"), hex("2A 01 E1 CA")}));
  EXPECT_EQ(b.twin.counters().discarded_bytes, 3u);
}

TEST(LuclDevice, GarbageBeforeAFrame) {
  BroomBench b;
  const Bytes out = b.bench.exchange(concat({hex("55 AA"), hex("2A 01 00 AB")}));
  EXPECT_EQ(out, concat({hex("2A 01 E1 CA"), hex("2A 01 E1 CA"), hex("2A 04 00 01 02 00 AD")}));
}

TEST(LuclDevice, TwoFramesInOneRead) {
  BroomBench b;
  const Bytes out = b.bench.exchange(hex("2A 01 00 AB 2A 01 03 A8"));
  EXPECT_EQ(out, concat({hex("2A 04 00 01 02 00 AD"), hex("2A 07 03 00 1E 55 4B 64 32 F8")}));
  EXPECT_EQ(b.twin.counters().requests, 2u);
}

TEST(LuclDevice, ByteAtATimeGivesTheSameReplies) {
  BroomBench whole, split;
  const Bytes requests = hex("2A 01 00 AB 2A 01 03 A8 2A 01 04 AF 2A 03 02 00 00 AB 2A 02 01 00 A9");
  const Bytes a = whole.bench.exchange(requests);
  const std::size_t mark = split.bench.sink.writes.size();
  split.bench.send_each_byte(requests);
  split.bench.step();
  EXPECT_EQ(split.bench.sink.bytes_since(mark), a);
  EXPECT_EQ(strict_frames(a).size(), 5u);
}

TEST(LuclDevice, FramesSplitAcrossSteps) {
  ScrtBench s;
  // One PARAMS_EFF request in three pieces, 10 ms apart.
  EXPECT_TRUE(s.bench.exchange(hex("2A")).empty());
  EXPECT_TRUE(s.bench.exchange(hex("01")).empty());
  const Bytes out = s.bench.exchange(hex("04 AF"));
  const auto frames = strict_frames(out);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].cmd, 0x04);
}

TEST(LuclDevice, SyncByteInAPayloadDoesNotConfuseTheParser) {
  BroomBench b;
  // General config with watchdog 42 (0x2A) and bridge hysteresis 42: stored and echoed.
  const Bytes payload = {0x00, 0x2A, 0x55, 0x4B, 0x64, 0x2A};
  const Bytes write = shim::lucl::encode_frame(0x03, payload);
  EXPECT_EQ(b.bench.exchange(write), write);
  EXPECT_EQ(b.twin.config_area(0x03), payload);
}

TEST(LuclDevice, BadChecksumIsReportedAndTheNextFrameAnswered) {
  BroomBench b;
  const Bytes out = b.bench.exchange(hex("2A 01 00 AC 2A 01 00 AB"));
  EXPECT_EQ(out, concat({hex("2A 01 E5 CE"), hex("2A 04 00 01 02 00 AD")}));
  EXPECT_EQ(b.twin.counters().bad_requests, 1u);
  EXPECT_TRUE(b.events.has_event("bad_request"));
}

TEST(LuclDevice, OversizedSizeByteIsABufferOverflow) {
  BroomBench b;
  const Bytes out = b.bench.exchange(hex("2A 7F"));
  EXPECT_EQ(out, hex("2A 01 E4 CF"));
  EXPECT_EQ(b.bench.exchange(hex("2A 00")), hex("2A 01 E2 C9"));
}

TEST(LuclDevice, AStalledPartialFrameIsDropped) {
  BroomBench b;
  EXPECT_TRUE(b.bench.exchange(hex("2A 03 02")).empty());
  b.bench.run(1.0);  // the driver died mid-frame; later it starts again from a fresh frame
  EXPECT_EQ(b.bench.exchange(hex("2A 01 00 AB")), hex("2A 04 00 01 02 00 AD"));
  EXPECT_TRUE(b.events.has_event("partial_frame_dropped"));
}

TEST(LuclDevice, AReopenedPortStartsFromIdle) {
  ScrtBench s;
  EXPECT_TRUE(s.bench.exchange(hex("2A 01")).empty());
  s.twin.on_port_reopened(s.bench.now());
  EXPECT_EQ(s.bench.exchange(hex("2A 01 0C A7")), hex("2A 02 0C 00 A4"));
}

TEST(LuclDevice, RepliesLeaveAfterTheConfiguredLatency) {
  BroomBench b;
  b.bench.run(0.1);
  const double t = b.bench.now();
  b.bench.exchange(hex("2A 01 00 AB"));
  ASSERT_EQ(b.bench.sink.writes.size(), 1u);
  EXPECT_NEAR(b.bench.sink.writes[0].t_s, t + b.params.reply_latency_s, 1e-9);
}

// Random noise, random fragmentation, with valid requests mixed in: the twins never throw
// and never write anything but complete, well-formed frames.
TEST(LuclDevice, FuzzNeverProducesAMalformedFrame) {
  sim::Random rng(12345);
  BroomBench b;
  ScrtBench s;
  const std::vector<Bytes> valid = {hex("2A 01 00 AB"), hex("2A 03 02 C3 6A 82"), hex("2A 02 01 00 A9"),
                                    hex("2A 01 0C A7"), hex("2A 02 01 0A A3"),    hex("2A 03 09 01 7D DC")};
  for (int round = 0; round < 3000; ++round) {
    Bytes chunk;
    const auto kind = rng.next_u64() % 4;
    if (kind == 0) {
      chunk = valid[rng.next_u64() % valid.size()];
    } else {
      const auto n = 1 + rng.next_u64() % 12;
      for (std::uint64_t i = 0; i < n; ++i)
        chunk.push_back(rng.next_u64() % 3 == 0 ? 0x2A : static_cast<std::uint8_t>(rng.next_u64()));
    }
    EXPECT_NO_THROW(b.bench.send(chunk));
    EXPECT_NO_THROW(s.bench.send(chunk));
    if (rng.next_u64() % 3 == 0) {
      b.bench.step();
      s.bench.step();
    }
  }
  b.bench.run(1.0);
  s.bench.run(1.0);
  std::string problem;
  EXPECT_FALSE(strict_frames(b.bench.sink.bytes_since(0), &problem).empty());
  EXPECT_EQ(problem, "");
  EXPECT_FALSE(strict_frames(s.bench.sink.bytes_since(0), &problem).empty());
  EXPECT_EQ(problem, "");
  for (const auto& w : b.bench.sink.writes) EXPECT_TRUE(strict_frames(w.bytes).size() == 1) << "one frame per write";
}

}  // namespace
}  // namespace lauv::test::lucl_test
