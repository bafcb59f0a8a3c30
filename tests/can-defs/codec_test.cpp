// The codec against bytes worked out by hand: Intel and Motorola, signed and unsigned,
// factor/offset, bit boundaries, saturation, and neighbours left alone.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "can_test_helpers.h"
#include "dbc.h"
#include "test_paths.h"

namespace lauv::can {
namespace {

using test::hex;
using test::make_signal;

std::array<std::uint8_t, 8> filled(std::uint8_t byte) {
  std::array<std::uint8_t, 8> d;
  d.fill(byte);
  return d;
}

TEST(Codec, IntelSigned16AtBit0) {
  const SignalDef s = make_signal(0, 16, ByteOrder::kIntel, true);
  std::array<std::uint8_t, 8> d{};
  EXPECT_TRUE(encode(s, -2, d.data()));
  EXPECT_EQ(hex(d), "FEFF000000000000");
  EXPECT_EQ(decode_raw(s, d.data()), -2);
  EXPECT_EQ(decode(s, d.data()), -2.0);
}

TEST(Codec, IntelSigned12AtBit12) {
  const SignalDef s = make_signal(12, 12, ByteOrder::kIntel, true);
  std::array<std::uint8_t, 8> d{};
  encode_raw(s, -1234, d.data());  // 12-bit two's complement 0xB2E: nibble E in byte 1's top, B2 in byte 2
  EXPECT_EQ(hex(d), "00E0B20000000000");
  EXPECT_EQ(decode_raw(s, d.data()), -1234);
  encode_raw(s, 2047, d.data());
  EXPECT_EQ(hex(d), "00F07F0000000000");
  EXPECT_EQ(decode_raw(s, d.data()), 2047);
  encode_raw(s, -2048, d.data());
  EXPECT_EQ(hex(d), "0000800000000000");
  EXPECT_EQ(decode_raw(s, d.data()), -2048);
}

TEST(Codec, IntelUnsigned12AtBit12ReadsTheSameBitsUnsigned) {
  const SignalDef s = make_signal(12, 12, ByteOrder::kIntel, false);
  const std::array<std::uint8_t, 8> d = {0x00, 0xE0, 0xB2, 0, 0, 0, 0, 0};
  EXPECT_EQ(decode_raw(s, d.data()), 0xB2E);
}

TEST(Codec, OneBitSignalsAtBothEnds) {
  const SignalDef first = make_signal(0, 1, ByteOrder::kIntel, false);
  const SignalDef last = make_signal(63, 1, ByteOrder::kIntel, false);
  const SignalDef motorola_last = make_signal(56, 1, ByteOrder::kMotorola, false);  // bit 0 of byte 7 either way
  std::array<std::uint8_t, 8> d{};
  EXPECT_TRUE(encode(last, 1, d.data()));
  EXPECT_EQ(hex(d), "0000000000000080");
  EXPECT_TRUE(encode(first, 1, d.data()));
  EXPECT_EQ(hex(d), "0100000000000080");
  EXPECT_TRUE(encode(motorola_last, 1, d.data()));
  EXPECT_EQ(hex(d), "0100000000000081");
  EXPECT_EQ(decode_raw(first, d.data()), 1);
  EXPECT_EQ(decode_raw(last, d.data()), 1);
  EXPECT_FALSE(encode(first, 2, d.data()));  // saturates to 1
  EXPECT_EQ(decode_raw(first, d.data()), 1);
}

TEST(Codec, OneBitSignedIsMinusOneOrZero) {
  const SignalDef s = make_signal(5, 1, ByteOrder::kIntel, true);
  std::array<std::uint8_t, 8> d{};
  EXPECT_TRUE(encode(s, -1, d.data()));
  EXPECT_EQ(hex(d), "2000000000000000");
  EXPECT_EQ(decode_raw(s, d.data()), -1);
  EXPECT_FALSE(encode(s, 1, d.data()));
  EXPECT_EQ(decode_raw(s, d.data()), 0);
}

TEST(Codec, SixtyFourBitIntelAndMotorola) {
  const SignalDef intel = make_signal(0, 64, ByteOrder::kIntel, false);
  const SignalDef motorola = make_signal(7, 64, ByteOrder::kMotorola, false);
  std::array<std::uint8_t, 8> d{};
  encode_raw(intel, 0x0123456789ABCDEF, d.data());
  EXPECT_EQ(hex(d), "EFCDAB8967452301");
  EXPECT_EQ(decode_raw(intel, d.data()), 0x0123456789ABCDEF);
  encode_raw(motorola, 0x0123456789ABCDEF, d.data());
  EXPECT_EQ(hex(d), "0123456789ABCDEF");
  EXPECT_EQ(decode_raw(motorola, d.data()), 0x0123456789ABCDEF);
}

TEST(Codec, SixtyFourBitSignedAndUnsignedExtremes) {
  const SignalDef s = make_signal(0, 64, ByteOrder::kIntel, true);
  const SignalDef u = make_signal(0, 64, ByteOrder::kIntel, false);
  std::array<std::uint8_t, 8> d{};
  EXPECT_TRUE(encode(s, -1, d.data()));
  EXPECT_EQ(hex(d), "FFFFFFFFFFFFFFFF");
  EXPECT_EQ(decode_raw(s, d.data()), -1);
  EXPECT_DOUBLE_EQ(decode(u, d.data()), 18446744073709551615.0);  // the same bits, unsigned
  EXPECT_FALSE(encode(s, 1e19, d.data()));
  EXPECT_EQ(decode_raw(s, d.data()), std::numeric_limits<std::int64_t>::max());
  EXPECT_FALSE(encode(s, -1e19, d.data()));
  EXPECT_EQ(decode_raw(s, d.data()), std::numeric_limits<std::int64_t>::min());
  EXPECT_TRUE(encode(u, 9223372036854775808.0, d.data()));  // 2^63
  EXPECT_EQ(hex(d), "0000000000000080");
  EXPECT_DOUBLE_EQ(decode(u, d.data()), 9223372036854775808.0);
  EXPECT_FALSE(encode(u, 1e30, d.data()));
  EXPECT_EQ(hex(d), "FFFFFFFFFFFFFFFF");
  EXPECT_FALSE(encode(u, -1, d.data()));
  EXPECT_EQ(hex(d), "0000000000000000");
}

TEST(Codec, MotorolaUnsigned12FromBit7) {
  const SignalDef s = make_signal(7, 12, ByteOrder::kMotorola, false);
  std::array<std::uint8_t, 8> d{};
  EXPECT_TRUE(encode(s, 0xABC, d.data()));
  EXPECT_EQ(hex(d), "ABC0000000000000");
  EXPECT_EQ(decode_raw(s, d.data()), 0xABC);
}

TEST(Codec, MotorolaSignedCrossingThreeBytesLeavesNeighbours) {
  // MSB at bit 3 of byte 0: bits 3..0 of byte 0, all of byte 1, bits 7..4 of byte 2.
  const SignalDef s = make_signal(3, 16, ByteOrder::kMotorola, true);
  auto d = filled(0xAA);
  EXPECT_TRUE(encode(s, -2, d.data()));  // 0xFFFE
  EXPECT_EQ(hex(d), "AFFFEAAAAAAAAAAA");
  EXPECT_EQ(decode_raw(s, d.data()), -2);
  encode_raw(s, 0x1234, d.data());
  EXPECT_EQ(hex(d), "A1234AAAAAAAAAAA");
  EXPECT_EQ(decode_raw(s, d.data()), 0x1234);
}

TEST(Codec, MotorolaAtTheEndOfTheFrame) {
  const SignalDef too_long = make_signal(59, 12, ByteOrder::kMotorola, false);  // MSB at bit 3 of byte 7: 4 bits left
  EXPECT_FALSE(signal_fits(too_long, 8));
  const SignalDef s = make_signal(51, 12, ByteOrder::kMotorola, false);  // bits 3..0 of byte 6, then byte 7
  EXPECT_TRUE(signal_fits(s, 8));
  EXPECT_FALSE(signal_fits(s, 7));
  std::array<std::uint8_t, 8> d{};
  encode_raw(s, 0xFED, d.data());
  EXPECT_EQ(hex(d), "0000000000000FED");
  EXPECT_EQ(decode_raw(s, d.data()), 0xFED);
}

TEST(Codec, SignalFitsChecksTheLength) {
  EXPECT_TRUE(signal_fits(make_signal(0, 64, ByteOrder::kIntel, false), 8));
  EXPECT_FALSE(signal_fits(make_signal(1, 64, ByteOrder::kIntel, false), 8));
  EXPECT_TRUE(signal_fits(make_signal(8, 8, ByteOrder::kIntel, false), 2));
  EXPECT_FALSE(signal_fits(make_signal(9, 8, ByteOrder::kIntel, false), 2));
  EXPECT_TRUE(signal_fits(make_signal(7, 16, ByteOrder::kMotorola, false), 2));
  EXPECT_FALSE(signal_fits(make_signal(7, 17, ByteOrder::kMotorola, false), 2));
  // Bit 0 of byte 0, then bit 7 of byte 1: needs two bytes.
  EXPECT_TRUE(signal_fits(make_signal(0, 2, ByteOrder::kMotorola, false), 2));
  EXPECT_FALSE(signal_fits(make_signal(0, 2, ByteOrder::kMotorola, false), 1));
  EXPECT_TRUE(signal_fits(make_signal(1, 2, ByteOrder::kMotorola, false), 1));
  EXPECT_FALSE(signal_fits(make_signal(8, 1, ByteOrder::kMotorola, false), 1));
  EXPECT_FALSE(signal_fits(make_signal(0, 0, ByteOrder::kIntel, false), 8));
  EXPECT_FALSE(signal_fits(make_signal(0, 65, ByteOrder::kIntel, false), 8));
  EXPECT_FALSE(signal_fits(make_signal(0, 1, ByteOrder::kIntel, false), 0));
}

TEST(Codec, FactorOffsetRoundTrips) {
  const SignalDef roll = make_signal(0, 16, ByteOrder::kIntel, true, 0.0001);
  std::array<std::uint8_t, 8> d{};
  EXPECT_TRUE(encode(roll, 0.0123, d.data()));
  EXPECT_EQ(hex(d, 2), "7B00");
  EXPECT_NEAR(decode(roll, d.data()), 0.0123, 1e-12);
  EXPECT_TRUE(encode(roll, -0.0871, d.data()));
  EXPECT_EQ(hex(d, 2), "99FC");  // -871 = 0xFC99
  EXPECT_NEAR(decode(roll, d.data()), -0.0871, 1e-12);

  const SignalDef temperature = make_signal(40, 8, ByteOrder::kIntel, false, 1, -40);
  EXPECT_TRUE(encode(temperature, 25, d.data()));
  EXPECT_EQ(d[5], 65);
  EXPECT_EQ(decode(temperature, d.data()), 25.0);
  EXPECT_TRUE(encode(temperature, -40, d.data()));
  EXPECT_EQ(d[5], 0);

  const SignalDef motorola = make_signal(7, 12, ByteOrder::kMotorola, true, 0.02, 1.5);
  d = {};
  EXPECT_TRUE(encode(motorola, -20.0, d.data()));  // (-20 - 1.5) / 0.02 = -1075 = 0xBCD (12 bits)
  EXPECT_EQ(hex(d, 2), "BCD0");
  EXPECT_NEAR(decode(motorola, d.data()), -20.0, 1e-12);
}

TEST(Codec, EncodeRoundsToTheNearestStep) {
  const SignalDef s = make_signal(0, 16, ByteOrder::kIntel, true, 0.0001);
  std::array<std::uint8_t, 8> d{};
  encode(s, 0.01234, d.data());
  EXPECT_EQ(decode_raw(s, d.data()), 123);
  encode(s, 0.01236, d.data());
  EXPECT_EQ(decode_raw(s, d.data()), 124);
  encode(s, -0.01236, d.data());
  EXPECT_EQ(decode_raw(s, d.data()), -124);
}

TEST(Codec, SaturationReturnsFalseAndLeavesNeighbours) {
  const SignalDef fin = make_signal(12, 12, ByteOrder::kIntel, true, 0.0005);
  auto d = filled(0x55);
  EXPECT_TRUE(encode(fin, 1.0235, d.data()));  // 2047, the top
  EXPECT_EQ(decode_raw(fin, d.data()), 2047);
  EXPECT_FALSE(encode(fin, 1.024, d.data()));  // 2048: one step too far
  EXPECT_EQ(decode_raw(fin, d.data()), 2047);
  EXPECT_EQ(hex(d), "55F57F5555555555");
  EXPECT_FALSE(encode(fin, -5.0, d.data()));
  EXPECT_EQ(decode_raw(fin, d.data()), -2048);
  EXPECT_EQ(hex(d), "5505805555555555");

  const SignalDef byte1 = make_signal(8, 8, ByteOrder::kIntel, false);
  d = filled(0x55);
  EXPECT_FALSE(encode(byte1, 300, d.data()));
  EXPECT_EQ(hex(d), "55FF555555555555");
  EXPECT_FALSE(encode(byte1, -3, d.data()));
  EXPECT_EQ(hex(d), "5500555555555555");
  EXPECT_FALSE(encode(byte1, std::nan(""), d.data()));
  EXPECT_EQ(hex(d), "5500555555555555");

  const SignalDef motorola = make_signal(3, 16, ByteOrder::kMotorola, false);
  d = filled(0xAA);
  EXPECT_FALSE(encode(motorola, 70000, d.data()));
  EXPECT_EQ(hex(d), "AFFFFAAAAAAAAAAA");
}

TEST(Codec, EncodingOneSignalKeepsTheOthers) {
  const Database db = Database::load_file(lauv::test::source_path("can-defs/lauv.dbc"));
  const MessageDef& m = db.message("MCU_ThrusterStatus");
  CanFrame f = make_frame(m);
  EXPECT_TRUE(encode(m.signal("ActualRpm"), -1234, f.data.data()));
  EXPECT_TRUE(encode(m.signal("Current"), 12.34, f.data.data()));
  EXPECT_TRUE(encode(m.signal("BusVoltage"), 24.5, f.data.data()));
  EXPECT_TRUE(encode(m.signal("Temperature"), 31, f.data.data()));
  EXPECT_TRUE(encode(m.signal("FaultSetpointClamped"), 1, f.data.data()));
  EXPECT_TRUE(encode(m.signal("FaultOvertemp"), 1, f.data.data()));
  EXPECT_DOUBLE_EQ(decode(m.signal("ActualRpm"), f.data.data()), -1234);
  EXPECT_NEAR(decode(m.signal("Current"), f.data.data()), 12.34, 1e-9);
  EXPECT_NEAR(decode(m.signal("BusVoltage"), f.data.data()), 24.5, 1e-9);
  EXPECT_DOUBLE_EQ(decode(m.signal("Temperature"), f.data.data()), 31);
  EXPECT_EQ(decode_raw(m.signal("FaultWatchdog"), f.data.data()), 0);
  EXPECT_EQ(decode_raw(m.signal("FaultSetpointClamped"), f.data.data()), 1);
  EXPECT_EQ(decode_raw(m.signal("FaultDisabled"), f.data.data()), 0);
  EXPECT_EQ(decode_raw(m.signal("FaultOvertemp"), f.data.data()), 1);
  // ActualRpm -1234 = 0xFB2E; Current 1234 = 0x4D2 and BusVoltage 2450 = 0x992 share byte 3; 31 degC + 40 = 0x47; faults 0b1010.
  EXPECT_EQ(hex(f.data), "2EFBD22499470A00");
}

TEST(Codec, MakeFrameTakesIdAndLength) {
  MessageDef m;
  m.id = 0x1ABCDE;
  m.extended = true;
  m.length = 5;
  const CanFrame f = make_frame(m);
  EXPECT_EQ(f.id, 0x1ABCDEu);
  EXPECT_TRUE(f.extended);
  EXPECT_FALSE(f.remote);
  EXPECT_EQ(f.len, 5);
  EXPECT_EQ(hex(f.data), "0000000000000000");
}

}  // namespace
}  // namespace lauv::can
