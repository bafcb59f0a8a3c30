#include "e2e.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <stdexcept>

namespace lauv::can {
namespace {

constexpr std::uint8_t kPolynomial = 0x2F;
constexpr std::uint8_t kFinalXor = 0xFF;
constexpr std::uint8_t kCounterModulo = 16;

constexpr std::array<std::uint8_t, 256> make_crc_table() {
  std::array<std::uint8_t, 256> table{};
  for (int byte = 0; byte < 256; ++byte) {
    auto crc = static_cast<std::uint8_t>(byte);
    for (int bit = 0; bit < 8; ++bit) {
      crc = static_cast<std::uint8_t>((crc & 0x80) != 0 ? (crc << 1) ^ kPolynomial : crc << 1);
    }
    table[static_cast<std::size_t>(byte)] = crc;
  }
  return table;
}
constexpr std::array<std::uint8_t, 256> kCrcTable = make_crc_table();

// The CRC is left out of its own input, so it must own a whole byte.
std::size_t crc_byte_index(const MessageDef& message, const SignalDef& crc) {
  const bool byte_aligned = crc.length == 8 && crc.start_bit % 8 == (crc.byte_order == ByteOrder::kIntel ? 0u : 7u);
  if (!byte_aligned) {
    throw std::invalid_argument(fmt::format("message '{}': Crc must be an 8-bit byte-aligned signal (start bit {}, {} bits)",
                                            message.name, crc.start_bit, crc.length));
  }
  return crc.start_bit / 8;
}

}  // namespace

std::uint8_t crc8_h2f(const std::uint8_t* bytes, std::size_t n, std::uint8_t crc) {
  for (std::size_t i = 0; i < n; ++i) crc = kCrcTable[crc ^ bytes[i]];
  return crc;
}

std::uint8_t frame_crc(const MessageDef& message, const CanFrame& frame) {
  const SignalDef* crc_signal = message.find_signal("Crc");
  if (crc_signal == nullptr) throw std::invalid_argument(fmt::format("message '{}' has no Crc signal", message.name));
  const std::size_t crc_index = crc_byte_index(message, *crc_signal);
  const std::size_t len = std::min<std::size_t>(frame.len, frame.data.size());
  if (crc_index >= len) {
    throw std::invalid_argument(fmt::format("message '{}': the Crc byte {} is beyond the frame's {} bytes", message.name, crc_index, len));
  }
  const std::array<std::uint8_t, 2> id_big_endian = {static_cast<std::uint8_t>(frame.id >> 8), static_cast<std::uint8_t>(frame.id)};
  std::uint8_t crc = crc8_h2f(id_big_endian.data(), id_big_endian.size());
  crc = crc8_h2f(frame.data.data(), crc_index, crc);
  crc = crc8_h2f(frame.data.data() + crc_index + 1, len - crc_index - 1, crc);
  return static_cast<std::uint8_t>(crc ^ kFinalXor);
}

void seal(const MessageDef& message, CanFrame& frame, std::uint8_t counter) {
  const SignalDef* crc_signal = message.find_signal("Crc");
  if (crc_signal != nullptr) crc_byte_index(message, *crc_signal);  // reject a bad layout before writing anything
  if (const SignalDef* counter_signal = message.find_signal("Counter")) {
    encode_raw(*counter_signal, counter % kCounterModulo, frame.data.data());
  }
  if (crc_signal != nullptr) encode_raw(*crc_signal, frame_crc(message, frame), frame.data.data());
}

E2eVerdict E2eReceiver::check(const MessageDef& message, const CanFrame& frame) {
  if (frame.len != message.length) return E2eVerdict::kWrongLength;
  if (const SignalDef* crc_signal = message.find_signal("Crc")) {
    if (decode_raw(*crc_signal, frame.data.data()) != frame_crc(message, frame)) return E2eVerdict::kBadCrc;
  }
  const SignalDef* counter_signal = message.find_signal("Counter");
  if (counter_signal == nullptr) return E2eVerdict::kOk;
  const auto counter = static_cast<std::uint8_t>(decode_raw(*counter_signal, frame.data.data()) % kCounterModulo);
  if (has_last_) {
    if (counter == last_counter_) return E2eVerdict::kStale;
    lost_ += static_cast<std::uint64_t>(static_cast<std::uint8_t>(counter - last_counter_ - 1) % kCounterModulo);
  }
  last_counter_ = counter;
  has_last_ = true;
  return E2eVerdict::kOk;
}

const char* to_string(E2eVerdict verdict) {
  switch (verdict) {
    case E2eVerdict::kOk: return "ok";
    case E2eVerdict::kWrongLength: return "wrong_length";
    case E2eVerdict::kBadCrc: return "bad_crc";
    case E2eVerdict::kStale: return "stale";
  }
  return "unknown";
}

}  // namespace lauv::can
