// E2E protection: CRC-8H2F against published check values, sealing, and the receiver's
// verdicts (bad CRC, repeats, counter jumps, wrong length).
#include <gtest/gtest.h>

#include <string_view>
#include <vector>

#include "can_test_helpers.h"
#include "dbc.h"
#include "e2e.h"
#include "test_paths.h"

namespace lauv::can {
namespace {

std::uint8_t crc_of(const std::vector<std::uint8_t>& bytes) {
  return static_cast<std::uint8_t>(crc8_h2f(bytes.data(), bytes.size()) ^ 0xFF);
}

// Bit by bit, straight from the definition, to check the table-driven version.
std::uint8_t reference_crc(const std::vector<std::uint8_t>& bytes) {
  std::uint8_t crc = 0xFF;
  for (std::uint8_t b : bytes) {
    crc ^= b;
    for (int i = 0; i < 8; ++i) crc = static_cast<std::uint8_t>((crc & 0x80) ? (crc << 1) ^ 0x2F : crc << 1);
  }
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

const Database& lauv_dbc() {
  static const Database db = Database::load_file(lauv::test::source_path("can-defs/lauv.dbc"));
  return db;
}

CanFrame sealed_euler(std::uint8_t counter, double roll = 0.0123) {
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  CanFrame f = make_frame(m);
  encode(m.signal("Roll"), roll, f.data.data());
  encode(m.signal("Pitch"), -0.0871, f.data.data());
  encode(m.signal("Yaw"), 0.7854, f.data.data());
  seal(m, f, counter);
  return f;
}

TEST(E2eCrc, CheckValueOf123456789Is0xDF) {
  constexpr std::string_view text = "123456789";
  EXPECT_EQ(crc_of(std::vector<std::uint8_t>(text.begin(), text.end())), 0xDF);
}

TEST(E2eCrc, AutosarCheckValues) {
  // AUTOSAR SWS CRC Library, CRC8H2F examples.
  EXPECT_EQ(crc_of({0x00, 0x00, 0x00, 0x00}), 0x12);
  EXPECT_EQ(crc_of({0xF2, 0x01, 0x83}), 0xC2);
  EXPECT_EQ(crc_of({0x0F, 0xAA, 0x00, 0x55}), 0xC6);
  EXPECT_EQ(crc_of({0x00, 0xFF, 0x55, 0x11}), 0x77);
  EXPECT_EQ(crc_of({0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}), 0x11);
  EXPECT_EQ(crc_of({0x92, 0x6B, 0x55}), 0x33);
  EXPECT_EQ(crc_of({0xFF, 0xFF, 0xFF, 0xFF}), 0x6C);
}

TEST(E2eCrc, ChainsAcrossCalls) {
  const std::vector<std::uint8_t> all = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  const std::uint8_t first = crc8_h2f(all.data(), 4);
  EXPECT_EQ(static_cast<std::uint8_t>(crc8_h2f(all.data() + 4, 5, first) ^ 0xFF), reference_crc(all));
  EXPECT_EQ(crc8_h2f(all.data(), 0), 0xFF);
}

TEST(E2eCrc, FrameCrcCoversIdBigEndianAndPayloadWithoutTheCrcByte) {
  const MessageDef& m = lauv_dbc().message("MCU_Heartbeat");  // ID 0x701
  CanFrame f = make_frame(m);
  f.data = {0x10, 0x20, 0x30, 0x40, 0x50, 0x60, 0x70, 0xEE};
  EXPECT_EQ(frame_crc(m, f), reference_crc({0x07, 0x01, 0x10, 0x20, 0x30, 0x40, 0x50, 0x60, 0x70}));
  f.data[7] = 0x00;  // the CRC byte itself does not count
  EXPECT_EQ(frame_crc(m, f), reference_crc({0x07, 0x01, 0x10, 0x20, 0x30, 0x40, 0x50, 0x60, 0x70}));
}

TEST(E2eCrc, SealWritesCounterThenCrc) {
  const CanFrame f = sealed_euler(21);  // counter modulo 16: 5
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  EXPECT_EQ(decode_raw(m.signal("Counter"), f.data.data()), 5);
  // Roll 123, Pitch -871 (0xFC99), Yaw 7854 (0x1EAE), Counter 5 in byte 6's high nibble.
  EXPECT_EQ(test::hex(f.data, 7), "7B0099FCAE1E50");
  EXPECT_EQ(f.data[7], reference_crc({0x00, 0x20, 0x7B, 0x00, 0x99, 0xFC, 0xAE, 0x1E, 0x50}));
  EXPECT_EQ(decode_raw(m.signal("Crc"), f.data.data()), frame_crc(m, f));
}

TEST(E2eReceiver, SealedFramePasses) {
  E2eReceiver r;
  EXPECT_EQ(r.check(lauv_dbc().message("AHRS_Euler"), sealed_euler(0)), E2eVerdict::kOk);
  EXPECT_EQ(r.lost_frames(), 0u);
}

TEST(E2eReceiver, AnyFlippedBitIsABadCrc) {
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  const CanFrame good = sealed_euler(1);
  for (std::size_t bit = 0; bit < 64; ++bit) {
    CanFrame f = good;
    f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1u << (bit % 8)));
    E2eReceiver r;
    EXPECT_EQ(r.check(m, f), E2eVerdict::kBadCrc) << "bit " << bit;
  }
}

TEST(E2eReceiver, TheIdIsProtectedToo) {
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  CanFrame f = sealed_euler(1);
  f.id = 0x21;  // a frame of another ID routed to AHRS_Euler
  E2eReceiver r;
  EXPECT_EQ(r.check(m, f), E2eVerdict::kBadCrc);
}

TEST(E2eReceiver, RepeatedFrameIsStale) {
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  E2eReceiver r;
  const CanFrame f = sealed_euler(7);
  EXPECT_EQ(r.check(m, f), E2eVerdict::kOk);
  EXPECT_EQ(r.check(m, f), E2eVerdict::kStale);
  EXPECT_EQ(r.check(m, sealed_euler(7, 0.5)), E2eVerdict::kStale);  // same counter, other data
  EXPECT_EQ(r.check(m, sealed_euler(8)), E2eVerdict::kOk);
  EXPECT_EQ(r.lost_frames(), 0u);
  r.reset();
  EXPECT_EQ(r.check(m, sealed_euler(8)), E2eVerdict::kOk);  // no history after a reset
}

TEST(E2eReceiver, CounterJumpsCountLostFrames) {
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  E2eReceiver r;
  EXPECT_EQ(r.check(m, sealed_euler(5)), E2eVerdict::kOk);
  EXPECT_EQ(r.check(m, sealed_euler(8)), E2eVerdict::kOk);  // 6 and 7 lost
  EXPECT_EQ(r.lost_frames(), 2u);
  EXPECT_EQ(r.check(m, sealed_euler(15)), E2eVerdict::kOk);  // 9..14 lost
  EXPECT_EQ(r.lost_frames(), 8u);
  EXPECT_EQ(r.check(m, sealed_euler(1)), E2eVerdict::kOk);  // wraps past 15: counter 0 lost
  EXPECT_EQ(r.lost_frames(), 9u);
  EXPECT_EQ(r.check(m, sealed_euler(2)), E2eVerdict::kOk);
  EXPECT_EQ(r.lost_frames(), 9u);
  EXPECT_EQ(r.check(m, sealed_euler(1)), E2eVerdict::kOk);  // one step back reads as 14 lost
  EXPECT_EQ(r.lost_frames(), 23u);
}

TEST(E2eReceiver, WrongLength) {
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  E2eReceiver r;
  CanFrame f = sealed_euler(3);
  f.len = 7;
  EXPECT_EQ(r.check(m, f), E2eVerdict::kWrongLength);
  f.len = 8;
  EXPECT_EQ(r.check(m, f), E2eVerdict::kOk);  // the short frame was not remembered
}

TEST(E2eReceiver, UnprotectedMessageChecksOnlyTheLength) {
  const Database db = Database::parse("BO_ 5 Plain: 2 A\n SG_ X : 0|16@1+ (1,0) [0|0] \"\" B\n", "plain.dbc");
  const MessageDef& m = db.message("Plain");
  CanFrame f = make_frame(m);
  f.data[0] = 0x42;
  seal(m, f, 9);  // nothing to write
  EXPECT_EQ(test::hex(f.data, 2), "4200");
  E2eReceiver r;
  EXPECT_EQ(r.check(m, f), E2eVerdict::kOk);
  EXPECT_EQ(r.check(m, f), E2eVerdict::kOk);  // no counter: repeats are fine
  f.len = 3;
  EXPECT_EQ(r.check(m, f), E2eVerdict::kWrongLength);
  EXPECT_THROW(frame_crc(m, f), std::invalid_argument);
}

TEST(E2eReceiver, CounterOnlyMessageDetectsRepeats) {
  const Database db = Database::parse("BO_ 5 Counted: 1 A\n SG_ Counter : 0|4@1+ (1,0) [0|15] \"\" B\n", "c.dbc");
  const MessageDef& m = db.message("Counted");
  CanFrame f = make_frame(m);
  seal(m, f, 4);
  EXPECT_EQ(f.data[0], 4);
  E2eReceiver r;
  EXPECT_EQ(r.check(m, f), E2eVerdict::kOk);
  EXPECT_EQ(r.check(m, f), E2eVerdict::kStale);
}

TEST(E2eReceiver, CrcMustBeAByteAlignedByte) {
  const Database db = Database::parse(R"(
BO_ 5 Odd: 8 A
 SG_ Counter : 0|4@1+ (1,0) [0|15] "" B
 SG_ Crc : 4|8@1+ (1,0) [0|255] "" B
BO_ 6 Motorola: 8 A
 SG_ Crc : 15|8@0+ (1,0) [0|255] "" B
BO_ 7 MotorolaShifted: 8 A
 SG_ Crc : 12|8@0+ (1,0) [0|255] "" B
)",
                                      "odd.dbc");
  CanFrame f = make_frame(db.message("Odd"));
  EXPECT_THROW(seal(db.message("Odd"), f, 1), std::invalid_argument);
  EXPECT_EQ(test::hex(f.data), "0000000000000000");  // nothing written
  E2eReceiver r;
  EXPECT_THROW(r.check(db.message("Odd"), f), std::invalid_argument);
  CanFrame g = make_frame(db.message("MotorolaShifted"));
  EXPECT_THROW(seal(db.message("MotorolaShifted"), g, 1), std::invalid_argument);

  // Motorola 15|8 is exactly byte 1.
  const MessageDef& motorola = db.message("Motorola");
  CanFrame h = make_frame(motorola);
  h.data = {0x11, 0x00, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88};
  seal(motorola, h, 0);
  EXPECT_EQ(h.data[1], reference_crc({0x00, 0x06, 0x11, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88}));
  EXPECT_EQ(r.check(motorola, h), E2eVerdict::kOk);
}

TEST(E2eReceiver, VerdictNames) {
  EXPECT_STREQ(to_string(E2eVerdict::kOk), "ok");
  EXPECT_STREQ(to_string(E2eVerdict::kWrongLength), "wrong_length");
  EXPECT_STREQ(to_string(E2eVerdict::kBadCrc), "bad_crc");
  EXPECT_STREQ(to_string(E2eVerdict::kStale), "stale");
}

}  // namespace
}  // namespace lauv::can
