#include "driver_protocols.h"

#include <cstring>

namespace lauv::test {

namespace {
std::uint8_t u8(const std::string& s, std::size_t i) { return static_cast<std::uint8_t>(s[i]); }
}  // namespace

std::vector<std::uint8_t> lucl_frame(std::uint8_t cmd, const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> f = {0x2A, static_cast<std::uint8_t>(payload.size() + 1), cmd};
  for (const auto b : payload) f.push_back(b);  // (insert() trips a g++ 12 -Warray-bounds false positive)
  std::uint8_t x = 0;
  for (const auto b : f) x = static_cast<std::uint8_t>(x ^ b);
  f.push_back(static_cast<std::uint8_t>(x | 0x80));
  return f;
}

std::uint16_t keller_crc(const std::string& bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const char c : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ static_cast<std::uint8_t>(c));
    for (int k = 0; k < 8; ++k) crc = static_cast<std::uint16_t>((crc & 1) ? (crc >> 1) ^ 0xA001 : crc >> 1);
  }
  return crc;
}

bool keller_crc_ok(const std::string& frame) {
  if (frame.size() < 4) return false;
  const std::uint16_t crc = keller_crc(frame.substr(0, frame.size() - 2));
  return u8(frame, frame.size() - 2) == (crc >> 8) && u8(frame, frame.size() - 1) == (crc & 0xFF);
}

bool gx3_checksum_ok(const std::string& frame) {
  if (frame.size() < 3) return false;
  std::uint16_t sum = 0;
  for (std::size_t i = 0; i + 2 < frame.size(); ++i) sum = static_cast<std::uint16_t>(sum + u8(frame, i));
  const auto sent = static_cast<std::uint16_t>((u8(frame, frame.size() - 2) << 8) | u8(frame, frame.size() - 1));
  return sent == sum;
}

float be_float(const std::string& bytes, std::size_t i) {
  std::uint32_t bits = 0;
  for (std::size_t k = 0; k < 4; ++k) bits = (bits << 8) | u8(bytes, i + k);
  float f = 0;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

}  // namespace lauv::test
