// A frame's exact length on the wire: hand-worked frames (the stuff bits named where they go),
// CRC-15 against the catalogue's check value, and the bounds every classical frame stays in.
#include "frame_bits.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace lauv::can {
namespace {

CanFrame frame(std::uint32_t id, std::uint8_t len, std::initializer_list<std::uint8_t> data = {}, bool extended = false,
               bool remote = false) {
  CanFrame f;
  f.id = id;
  f.len = len;
  f.extended = extended;
  f.remote = remote;
  std::size_t i = 0;
  for (std::uint8_t b : data) f.data[i++] = b;
  return f;
}

// The CRC, the bits before stuffing, the stuff bits and the whole frame, as worked by hand.
void expect_bits(const WireBits& w, std::uint16_t crc15, int unstuffed, int stuff, int total) {
  EXPECT_EQ(w.crc15, crc15);
  EXPECT_EQ(w.unstuffed_bits, unstuffed);
  EXPECT_EQ(w.stuff_bits, stuff);
  EXPECT_EQ(w.total_bits, total);
}

TEST(FrameBits, Crc15IsTheCatalogueOne) {
  // CRC-15/CAN: width 15, poly 0x4599, init 0, no reflection, no xorout; check("123456789") = 0x059E.
  const char* check = "123456789";
  EXPECT_EQ(crc15_of_bytes(reinterpret_cast<const std::uint8_t*>(check), std::strlen(check)), 0x059E);
  const std::uint8_t zeros[19] = {};
  EXPECT_EQ(crc15_of_bits(zeros, 19), 0);  // an all-dominant header: the register never leaves 0
}

TEST(FrameBits, AllDominantFrameIsStuffedEveryFifthBit) {
  // ID 0x000, data frame, DLC 0: SOF, 11 ID bits, RTR, IDE, r0 and the 4 DLC bits are 19 zeros;
  // their CRC is 0, so 34 zeros up to the end of the CRC. A recessive stuff bit follows zeros
  // 5, 10, ..., 30 (each stuff bit starts a run of its own): 6. 34 + 6 + 13 = 53.
  expect_bits(wire_bits(frame(0x000, 0)), 0, 34, 6, 53);
}

TEST(FrameBits, HighestStandardIdWithoutData) {
  // ID 0x7FF, DLC 0: 0 | 11111 [0] 11111 [0] 1 | 0 0 0 0000 -> 00000 [1] after the fifth zero
  // (RTR, IDE, r0 and two DLC bits), then the last 2 DLC zeros and the CRC 0x272F =
  // 010 0111 0010 1111, which starts with a zero (3 in a row) and has no run of five: 3 stuff bits.
  expect_bits(wire_bits(frame(0x7FF, 0)), 0x272F, 34, 3, 50);
}

TEST(FrameBits, EightByteFramesLieBetweenTheUnstuffedLengthAndTheWorstCase) {
  // 8 data bytes, standard ID: 98 bits to the end of the CRC, + 13 = 111 unstuffed; at most one
  // stuff bit per 4 bits after the first: (98 - 1) / 4 = 24, 135 bits.
  const WireBits alternating = wire_bits(frame(0x010, 8, {0x55, 0x55, 0x55, 0x55, 0x55, 0x55, 0x55, 0x55}));
  EXPECT_EQ(alternating.unstuffed_bits, 98);
  EXPECT_EQ(alternating.crc15, 0x0143);
  // After SOF and the ID's first four zeros; after the ID's last four zeros with RTR, IDE and r0;
  // in the CRC's leading zeros (after the data's last recessive bit).
  EXPECT_EQ(alternating.stuff_bits, 3);
  EXPECT_EQ(alternating.total_bits, 114);
  const WireBits ones = wire_bits(frame(0x7FF, 8, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
  EXPECT_EQ(ones.crc15, 0x4C89);
  EXPECT_EQ(ones.stuff_bits, 15);  // 2 in the ID, 12 in the 64 recessive data bits (the first run starts in the DLC), 1 in the CRC
  EXPECT_EQ(ones.total_bits, 126);
  EXPECT_NEAR(frame_time_s(frame(0x010, 8, {0x55, 0x55, 0x55, 0x55, 0x55, 0x55, 0x55, 0x55}), 500000.0), 228e-6, 1e-12);

  std::mt19937 random(7);
  for (int k = 0; k < 20000; ++k) {
    CanFrame f = frame(random() & 0x7FFu, 8);
    for (auto& b : f.data) b = static_cast<std::uint8_t>(random() & 0xFFu);
    const WireBits w = wire_bits(f);
    ASSERT_GE(w.total_bits, 111);
    ASSERT_LE(w.total_bits, 135);
  }
}

TEST(FrameBits, ExtendedAndRemoteFrames) {
  // Extended: SOF, 11 base ID bits, SRR, IDE, 18 extension bits, RTR, r1, r0, DLC: 39 bits before
  // the data; 0x1ABCDEF0 with AA 55: 39 + 16 + 15 = 70. Stuff bits: the base ID 0x6AF ends in
  // 1111 and SRR is recessive (five ones: [0]); the extension 0x0DEF0 ends in 0000 and RTR is
  // dominant (five zeros: [1]); one in the CRC.
  expect_bits(wire_bits(frame(0x1ABCDEF0, 2, {0xAA, 0x55}, true)), 0x7B54, 70, 3, 86);
  // A remote frame has its DLC but no data field: 19 + 15 bits whatever the DLC says.
  expect_bits(wire_bits(frame(0x010, 8, {}, false, true)), 0x7E3D, 34, 2, 49);
  // Extended ID 0, DLC 0: 54 bits, the zeros stuffed as above wherever five meet.
  expect_bits(wire_bits(frame(0, 0, {}, true)), 0x4610, 54, 7, 74);
}

TEST(FrameBits, ArbitrationGoesToTheFirstDominantBit) {
  const auto key = [](const CanFrame& f) { return arbitration_key(f); };
  EXPECT_LT(key(frame(0x010, 8)), key(frame(0x011, 0)));               // the lower ID
  EXPECT_LT(key(frame(0x010, 8)), key(frame(0x010, 8, {}, false, true)));  // data before remote
  EXPECT_LT(key(frame(0x010, 0)), key(frame(0x010u << 18, 0, {}, true)));  // standard before extended of that base
  EXPECT_LT(key(frame(0x00F, 0, {}, false, true)), key(frame(0x010u << 18, 0, {}, true)));
  EXPECT_LT(key(frame(0x010u << 18 | 5, 0, {}, true)), key(frame(0x010u << 18 | 6, 0, {}, true)));
  EXPECT_LT(key(frame(0x010u << 18 | 0x3FFFF, 0, {}, true)), key(frame(0x011, 0)));  // the base ID decides first
}

}  // namespace
}  // namespace lauv::can
