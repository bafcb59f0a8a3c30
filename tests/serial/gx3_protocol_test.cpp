// 3DM-GX3 twin: every microstrain-3dm-gx3.md test vector byte for byte, exact reply lengths,
// EEPROM words, soft reset then port reopen, polled only, fragmentation and bad commands.
#include <gtest/gtest.h>

#include "gx3_dune_decoder.h"
#include "keller_ahrs_harness.h"
#include "keller_ahrs_params.h"
#include "microstrain_3dm_gx3_twin.h"
#include "random.h"

namespace lauv::test {
namespace {

const Bytes kE9 = hex("E9");
const Bytes kCC = hex("CC");
const Bytes kSoftReset = hex("FE 9E 3A");

const Bytes kFrame1 = hex(
    "CC 00 00 00 00 00 00 00 00 BF 80 00 00 00 00 00 "
    "00 00 00 00 00 00 00 00 00 3E 4C CC CD 00 00 00 "
    "00 3E CC CC CD 3F 80 00 00 00 00 00 00 00 00 00 "
    "00 00 00 00 00 3F 80 00 00 00 00 00 00 00 00 00 "
    "00 00 00 00 00 3F 80 00 00 00 00 F4 24 0A 26");
const Bytes kFrame2 = hex(
    "CC 3D B2 7E B6 BE 31 23 9B BF 7B 26 C4 3C 23 D7 "
    "0A BC A3 D7 0A 3D 4C CC CD 3E 19 99 9A BD 4C CC "
    "CD 3E C2 8F 5C 3F 5C DB DE 3E FF 06 9E BD B2 7E "
    "B6 BE F5 66 6D 3F 5C 45 84 3E 31 23 9B 3E 25 06 "
    "34 BD DC 18 22 3F 7B 26 C4 01 23 45 67 23 4C");

struct Gx3Bench {
  SerialWorld world;
  RecordingSink sink;
  shim::Microstrain3dmGx3Twin twin;
  explicit Gx3Bench(shim::Microstrain3dmGx3Params params = {}, sim::AhrsParams sensor = {})
      : twin(params, sensor, world.environment, 3, &sink) {
    connect(twin, world, sink);
  }
  Bytes send(const Bytes& command, double t_s) { return exchange(twin, world, sink, command, t_s, 0.02); }
};

TEST(Gx3Params, DeclaredWithDefaultsInRange) {
  shim::Microstrain3dmGx3Params p;
  ParamChecker checker;
  p.visit(checker);
  EXPECT_EQ(checker.keys.size(), 5u);
  EXPECT_TRUE(checker.keys.count("boot_time_s"));
  EXPECT_LT(p.boot_time_s, 3.0);  // DUNE flags 3 s without data
}

TEST(Gx3Frames, BuildersGiveTheSpecVectors) {
  EXPECT_EQ(shim::gx3_firmware_reply(1130), hex("E9 00 00 04 6A 01 57"));
  EXPECT_EQ(shim::gx3_eeprom_reply(0xE5, 0x0000), hex("E5 00 00 00 E5"));
  EXPECT_EQ(shim::gx3_eeprom_reply(0xE4, 0x94FF), hex("E4 94 FF 02 77"));
  EXPECT_EQ(shim::gx3_eeprom_reply(0xE4, 0xBDAA), hex("E4 BD AA 02 4B"));
  EXPECT_EQ(shim::gx3_eeprom_reply(0xE5, 0x94FF), hex("E5 94 FF 02 78"));
  EXPECT_EQ(std::bit_cast<std::uint32_t>(-0.083292f), 0xBDAA94FFu);  // X hard-iron in the E4 vectors
  EXPECT_EQ(shim::gx3_read_eeprom_request(0x0400), hex("E5 00 04 00"));
  EXPECT_EQ(shim::gx3_write_eeprom_request(0x0400, 0x94FF), hex("E4 C1 29 00 04 00 94 FF"));
  EXPECT_EQ(shim::gx3_soft_reset_request(), kSoftReset);

  shim::Gx3Measurement m1;
  m1.acceleration_g = {0.0f, 0.0f, -1.0f};
  m1.magnetic_field_G = {0.2f, 0.0f, 0.4f};
  m1.orientation = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  m1.timer_ticks = 62500;
  EXPECT_EQ(shim::gx3_cc_reply(m1), kFrame1);
  EXPECT_EQ(shim::gx3_checksum(kFrame1.data(), 77), 0x0A26);

  shim::Gx3Measurement m2;
  m2.acceleration_g = {gx3_float(kFrame2, 1), gx3_float(kFrame2, 5), gx3_float(kFrame2, 9)};
  m2.angular_rate_rad_s = {0.01f, -0.02f, 0.05f};
  m2.magnetic_field_G = {0.15f, -0.05f, 0.38f};
  for (std::size_t i = 0; i < 9; ++i) m2.orientation[i] = gx3_float(kFrame2, 37 + 4 * i);
  m2.timer_ticks = 0x01234567;
  EXPECT_EQ(shim::gx3_cc_reply(m2), kFrame2);
  EXPECT_NEAR(m2.acceleration_g[0], 0.087156, 1e-6);
  EXPECT_NEAR(m2.orientation[4], 0.860436, 1e-6);
}

TEST(Gx3DuneDecoder, AcceptsTheSpecFramesWithTheSpecsResults) {
  const auto f1 = dune_decode_cc(kFrame1);
  ASSERT_TRUE(f1.has_value());
  EXPECT_DOUBLE_EQ(f1->acceleration_m_s2[2], -9.80665);
  EXPECT_EQ(f1->phi_rad, 0.0);
  EXPECT_EQ(f1->theta_rad, 0.0);
  EXPECT_EQ(f1->psi_rad, 0.0);
  EXPECT_DOUBLE_EQ(f1->time_s, 1.0);
  const auto f2 = dune_decode_cc(kFrame2);
  ASSERT_TRUE(f2.has_value());
  EXPECT_NEAR(f2->acceleration_m_s2[0], 0.8547, 1e-4);
  EXPECT_NEAR(f2->acceleration_m_s2[1], -1.6964, 1e-4);
  EXPECT_NEAR(f2->acceleration_m_s2[2], -9.6209, 1e-4);
  EXPECT_NEAR(f2->phi_rad / kDeg, 10.0, 1e-3);
  EXPECT_NEAR(f2->theta_rad / kDeg, 5.0, 1e-3);
  EXPECT_NEAR(f2->psi_rad / kDeg, 30.0, 1e-3);
  EXPECT_NEAR(f2->time_s, 305.419888, 1e-6);
  Bytes bad = kFrame1;
  bad[78] ^= 1;
  EXPECT_FALSE(dune_decode_cc(bad).has_value());
  EXPECT_FALSE(dune_decode_cc(Bytes(kFrame1.begin(), kFrame1.end() - 1)).has_value());
}

TEST(Gx3Twin, EveryCommandVectorByteForByte) {
  Gx3Bench g;
  EXPECT_EQ(g.send(kE9, 1.0), hex("E9 00 00 04 6A 01 57"));
  for (const char* address : {"04 00", "04 02", "04 04", "04 06", "04 08", "04 0A"})
    EXPECT_EQ(g.send(hex(std::string("E5 00 ") + address), 1.1), hex("E5 00 00 00 E5")) << address;
  EXPECT_EQ(g.send(hex("E4 C1 29 00 04 00 94 FF"), 1.2), hex("E4 94 FF 02 77"));
  EXPECT_EQ(g.send(hex("E4 C1 29 00 04 02 BD AA"), 1.3), hex("E4 BD AA 02 4B"));
  EXPECT_EQ(g.send(hex("E5 00 04 00"), 1.4), hex("E5 94 FF 02 78"));
  EXPECT_EQ(g.send(hex("E5 00 04 02"), 1.45), shim::gx3_eeprom_reply(0xE5, 0xBDAA));
  EXPECT_TRUE(g.send(kSoftReset, 1.5).empty());
  EXPECT_TRUE(g.sink.has_event("soft_reset"));
  EXPECT_EQ(g.twin.counters().requests, 12u);
}

TEST(Gx3Twin, RepliesAtOnceAfterTheLatencyAndNeverUnsolicited) {
  Gx3Bench g;
  RecordingSink& sink = g.sink;
  run(g.twin, g.world, sink, 0.0, 10.0);
  EXPECT_TRUE(sink.writes.empty()) << "polled mode: nothing without a command";
  const auto w = exchange_writes(g.twin, g.world, sink, kCC, 10.0, 0.1);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NEAR(w[0].t_s, 10.0005, 1e-12);
  EXPECT_EQ(w[0].bytes.size(), 79u);
  EXPECT_TRUE(dune_decode_cc(w[0].bytes).has_value());
  EXPECT_EQ(g.twin.default_baud(), 115200);
}

TEST(Gx3Twin, FiftyHertzPollsGetFiftyFramesASecondOnePerPoll) {
  Gx3Bench g;
  auto w = g.world.view();
  double t = 1.0;
  for (int i = 0; i < 500; ++i, t += 0.02) {
    g.twin.receive(kCC.data(), 1, t, w);
    run(g.twin, g.world, g.sink, t, t + 0.02);
  }
  ASSERT_EQ(g.sink.writes.size(), 500u);
  for (std::size_t i = 0; i < g.sink.writes.size(); ++i) {
    const auto& f = g.sink.writes[i];
    ASSERT_EQ(f.bytes.size(), 79u);
    const auto s = dune_decode_cc(f.bytes);
    ASSERT_TRUE(s.has_value());
    EXPECT_NEAR(s->time_s, 1.0 + 0.02 * static_cast<double>(i), 1.0 / 62500.0);  // 16 us timer
    if (i > 0) {
      EXPECT_NEAR(f.t_s - g.sink.writes[i - 1].t_s, 0.02, 1e-9);
    }
  }
}

TEST(Gx3Twin, SoftResetThenPortReopenSilentWhileBootingEepromKept) {
  shim::Microstrain3dmGx3Params p;
  p.boot_time_s = 0.4;
  Gx3Bench g(p);
  g.send(hex("E4 C1 29 00 04 00 A7 B9"), 1.0);
  g.send(hex("E4 C1 29 00 04 02 BD 2B"), 1.01);
  // DUNE: FE 9E 3A, close and reopen the port, poll at once.
  EXPECT_TRUE(g.send(kSoftReset, 1.02).empty());
  g.twin.on_port_reopened(1.021);
  EXPECT_TRUE(g.twin.booting(1.03));
  EXPECT_TRUE(g.send(kCC, 1.03).empty());
  EXPECT_TRUE(g.send(kE9, 1.2).empty());
  EXPECT_TRUE(g.send(hex("E5 00 04 00"), 1.4).empty());
  // Booted: answers normally, with the new words.
  EXPECT_FALSE(g.twin.booting(1.43));
  EXPECT_EQ(g.send(kE9, 1.43), hex("E9 00 00 04 6A 01 57"));
  EXPECT_EQ(g.send(hex("E5 00 04 00"), 1.44), shim::gx3_eeprom_reply(0xE5, 0xA7B9));
  EXPECT_EQ(g.send(hex("E5 00 04 02"), 1.45), shim::gx3_eeprom_reply(0xE5, 0xBD2B));
  // The timer restarted with the firmware.
  const auto s = dune_decode_cc(g.send(kCC, 1.52));
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->time_s, 0.5, 1e-4);
}

TEST(Gx3Twin, BytesAfterTheResetInTheSameWriteAreLost) {
  Gx3Bench g;
  EXPECT_TRUE(g.send(concat({kSoftReset, kE9}), 1.0).empty());
  EXPECT_EQ(g.send(kE9, 2.0).size(), 7u);
}

TEST(Gx3Twin, PowerCycleBootsAgainAndKeepsTheEeprom) {
  Gx3Bench g;
  g.send(hex("E4 C1 29 00 04 08 12 34"), 1.0);
  g.twin.reset(2.0);
  EXPECT_TRUE(g.send(kE9, 2.1).empty());
  EXPECT_EQ(g.send(hex("E5 00 04 08"), 2.6), shim::gx3_eeprom_reply(0xE5, 0x1234));
  EXPECT_EQ(g.twin.eeprom_word(0x0408), 0x1234);
  EXPECT_EQ(g.twin.eeprom_word(0x0409), 0x1234);  // odd addresses read their even word
  EXPECT_EQ(g.twin.eeprom_word(0x0500), 0x0000);  // never written
}

TEST(Gx3Twin, PortReopenDropsAReplyStillQueued) {
  Gx3Bench g;
  auto w = g.world.view();
  g.twin.receive(kCC.data(), 1, 1.0, w);
  g.twin.on_port_reopened(1.0001);
  run(g.twin, g.world, g.sink, 1.0, 1.1);
  EXPECT_TRUE(g.sink.writes.empty());
  EXPECT_EQ(g.send(kE9, 1.2).size(), 7u);
}

TEST(Gx3Twin, UnknownCommandsAndWrongConfirmationBytesAreIgnored) {
  Gx3Bench g;
  EXPECT_TRUE(g.send(hex("C2 00 FA 55"), 1.0).empty());  // not commands DUNE uses: no reply
  EXPECT_TRUE(g.send(hex("E4 C1 28 00 04 00 94 FF"), 1.1).empty());
  EXPECT_EQ(g.twin.eeprom_word(0x0400), 0x0000);
  EXPECT_TRUE(g.send(hex("E5 01 04 00"), 1.2).empty());
  EXPECT_TRUE(g.send(hex("FE 9E 3B"), 1.3).empty());
  EXPECT_FALSE(g.twin.booting(1.31));  // not reset
  EXPECT_EQ(g.send(kE9, 1.31), hex("E9 00 00 04 6A 01 57"));
  EXPECT_GE(g.twin.counters().bad_requests, 3u);
  EXPECT_TRUE(g.sink.has_event("bad_command"));
}

TEST(Gx3Twin, CommandsInAnyFragmentation) {
  Gx3Bench g;
  // One byte per step: one reply, after the last byte.
  const Bytes write = hex("E4 C1 29 00 04 04 E4 71");
  auto w = g.world.view();
  for (std::size_t i = 0; i < write.size(); ++i) {
    g.twin.receive(&write[i], 1, 1.0 + 0.01 * static_cast<double>(i), w);
    run(g.twin, g.world, g.sink, 1.0 + 0.01 * static_cast<double>(i), 1.01 + 0.01 * static_cast<double>(i));
  }
  ASSERT_EQ(g.sink.writes.size(), 1u);
  EXPECT_EQ(g.sink.writes[0].bytes, hex("E4 E4 71 02 39"));
  EXPECT_GE(g.sink.writes[0].t_s, 1.07);
  // DUNE's whole start-up in one write: replies in order, each of its exact length.
  Bytes burst = kE9;
  for (std::uint16_t a = 0x0400; a <= 0x040A; a = static_cast<std::uint16_t>(a + 2))
    burst = concat({burst, shim::gx3_read_eeprom_request(a)});
  burst = concat({burst, kCC});
  const Bytes out = g.send(burst, 2.0);
  ASSERT_EQ(out.size(), 7u + 6u * 5u + 79u);
  EXPECT_EQ(Bytes(out.begin(), out.begin() + 7), hex("E9 00 00 04 6A 01 57"));
  EXPECT_EQ(Bytes(out.begin() + 7 + 2 * 5, out.begin() + 7 + 3 * 5), hex("E5 E4 71 02 3A"));
  EXPECT_TRUE(dune_decode_cc(Bytes(out.end() - 79, out.end())).has_value());
}

TEST(Gx3Twin, AnIncompleteCommandTimesOutInsteadOfSwallowingTheNextPoll) {
  Gx3Bench g;
  EXPECT_TRUE(exchange(g.twin, g.world, g.sink, hex("E5 00"), 1.0, 0.2).empty());
  EXPECT_EQ(g.send(kCC, 1.2).size(), 79u);
}

TEST(Gx3Twin, UnreadableAtTheWrongBaud) {
  Gx3Bench g;
  g.twin.on_baud_changed(9600, 1.0);
  EXPECT_TRUE(g.send(kE9, 1.1).empty());
  g.twin.on_baud_changed(115200, 1.2);
  EXPECT_EQ(g.send(kE9, 1.3).size(), 7u);
}

TEST(Gx3Twin, NeverAPartialOrMalformedReplyWhateverComesIn) {
  Gx3Bench g;
  sim::Random random(5);
  const std::vector<Bytes> commands = {kE9, kCC, hex("E5 00 04 00"), hex("E4 C1 29 00 04 06 3D 01")};
  Bytes stream;
  for (int i = 0; i < 300; ++i) {
    if (random.uniform() < 0.3) {
      const auto n = 1 + random.next_u64() % 5;
      for (std::uint64_t j = 0; j < n; ++j) {
        auto b = static_cast<std::uint8_t>(random.next_u64());
        if (b == 0xFE) b = 0x00;  // keep it awake
        stream.push_back(b);
      }
    }
    const Bytes& c = commands[random.next_u64() % commands.size()];
    stream.insert(stream.end(), c.begin(), c.end());
  }
  auto w = g.world.view();
  double t = 1.0;
  for (std::size_t at = 0; at < stream.size(); t += 0.01) {
    const std::size_t n = std::min<std::size_t>(stream.size() - at, 1 + random.next_u64() % 10);
    g.twin.receive(stream.data() + at, n, t, w);
    run(g.twin, g.world, g.sink, t, t + 0.01);
    at += n;
  }
  run(g.twin, g.world, g.sink, t, t + 0.2);
  std::size_t frames = 0;
  for (const auto& write : g.sink.writes) {  // one whole frame per write
    ASSERT_FALSE(write.bytes.empty());
    ASSERT_EQ(write.bytes.size(), gx3_reply_bytes(write.bytes[0])) << hex_of(write.bytes);
    ASSERT_TRUE(shim::gx3_checksum_ok(write.bytes.data(), write.bytes.size()));
    ++frames;
  }
  EXPECT_GT(frames, 250u);
}

}  // namespace
}  // namespace lauv::test
