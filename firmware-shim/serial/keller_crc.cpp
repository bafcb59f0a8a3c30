#include "keller_crc.h"

#include <array>

namespace lauv::shim {

namespace {
constexpr std::array<std::uint16_t, 256> make_crc_table() {
  std::array<std::uint16_t, 256> table{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned crc = i;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1u) != 0 ? (crc >> 1) ^ 0xA001u : crc >> 1;
    table[i] = static_cast<std::uint16_t>(crc);
  }
  return table;
}
constexpr std::array<std::uint16_t, 256> kCrcTable = make_crc_table();
}  // namespace

std::uint16_t keller_crc16(const std::uint8_t* data, std::size_t n) {
  unsigned crc = 0xFFFF;
  for (std::size_t i = 0; i < n; ++i) crc = (crc >> 8) ^ kCrcTable[(crc ^ data[i]) & 0xFFu];
  return static_cast<std::uint16_t>(crc);
}

bool keller_crc_ok(const std::uint8_t* frame, std::size_t n) {
  if (n < 3) return false;
  const std::uint16_t crc = keller_crc16(frame, n - 2);
  return frame[n - 2] == (crc >> 8) && frame[n - 1] == (crc & 0xFFu);
}

void append_keller_crc(std::vector<std::uint8_t>& frame) {
  const std::uint16_t crc = keller_crc16(frame.data(), frame.size());
  frame.push_back(static_cast<std::uint8_t>(crc >> 8));
  frame.push_back(static_cast<std::uint8_t>(crc & 0xFFu));
}

}  // namespace lauv::shim
