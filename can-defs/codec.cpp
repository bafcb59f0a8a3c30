// The signal codec. The 8 data bytes are one 64-bit word: read little-endian for Intel
// signals and big-endian for Motorola ones, a signal is then a plain shift and mask. In the
// big-endian word DBC's sawtooth bit (byte b, bit k) sits at (7 - b) * 8 + k, so a Motorola
// signal's start bit (its MSB) maps there and its LSB is length - 1 below.
#include <bit>
#include <cassert>
#include <cmath>
#include <cstring>

#include "dbc.h"

namespace lauv::can {
namespace {

std::uint64_t low_bits_mask(std::uint32_t length) { return length >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << length) - 1; }

std::uint64_t byte_swapped_unless(std::endian order, std::uint64_t word) {
  return std::endian::native == order ? word : __builtin_bswap64(word);
}

std::uint64_t load_word(ByteOrder order, const std::uint8_t* data) {
  std::uint64_t word;
  std::memcpy(&word, data, sizeof word);
  return byte_swapped_unless(order == ByteOrder::kIntel ? std::endian::little : std::endian::big, word);
}

void store_word(ByteOrder order, std::uint64_t word, std::uint8_t* data) {
  word = byte_swapped_unless(order == ByteOrder::kIntel ? std::endian::little : std::endian::big, word);
  std::memcpy(data, &word, sizeof word);
}

std::uint32_t motorola_msb_position(std::uint32_t start_bit) { return (7 - start_bit / 8) * 8 + start_bit % 8; }

// Where the signal's LSB is in the word load_word gives for its byte order.
std::uint32_t lsb_position(const SignalDef& s) {
  if (s.byte_order == ByteOrder::kIntel) return s.start_bit;
  return motorola_msb_position(s.start_bit) - (s.length - 1);
}

std::uint64_t extract_bits(const SignalDef& s, const std::uint8_t* data) {
  assert(signal_fits(s, 8));
  return (load_word(s.byte_order, data) >> lsb_position(s)) & low_bits_mask(s.length);
}

std::int64_t sign_extended(std::uint64_t bits, std::uint32_t length) {
  const std::uint32_t unused = 64 - length;
  return static_cast<std::int64_t>(bits << unused) >> unused;  // arithmetic shift (C++20)
}

}  // namespace

bool signal_fits(const SignalDef& signal, std::size_t length_bytes) {
  if (signal.length < 1 || signal.length > 64 || length_bytes > 8) return false;
  const std::size_t frame_bits = length_bytes * 8;
  if (signal.byte_order == ByteOrder::kIntel) return std::size_t{signal.start_bit} + signal.length <= frame_bits;
  if (signal.start_bit >= frame_bits) return false;
  const std::uint32_t msb = motorola_msb_position(signal.start_bit);
  if (signal.length - 1 > msb) return false;
  // The LSB's byte must be inside the frame too: in the big-endian word that is bit >= 64 - frame_bits.
  return msb - (signal.length - 1) >= 64 - frame_bits;
}

std::int64_t decode_raw(const SignalDef& signal, const std::uint8_t* data) {
  const std::uint64_t bits = extract_bits(signal, data);
  return signal.is_signed ? sign_extended(bits, signal.length) : static_cast<std::int64_t>(bits);
}

double decode(const SignalDef& signal, const std::uint8_t* data) {
  const std::uint64_t bits = extract_bits(signal, data);
  const double raw = signal.is_signed ? static_cast<double>(sign_extended(bits, signal.length)) : static_cast<double>(bits);
  return raw * signal.factor + signal.offset;
}

void encode_raw(const SignalDef& signal, std::int64_t raw, std::uint8_t* data) {
  assert(signal_fits(signal, 8));
  const std::uint32_t shift = lsb_position(signal);
  const std::uint64_t mask = low_bits_mask(signal.length) << shift;
  const std::uint64_t word = load_word(signal.byte_order, data);
  store_word(signal.byte_order, (word & ~mask) | ((static_cast<std::uint64_t>(raw) << shift) & mask), data);
}

bool encode(const SignalDef& signal, double physical, std::uint8_t* data) {
  const double steps = std::round((physical - signal.offset) / signal.factor);
  if (std::isnan(steps)) {
    encode_raw(signal, 0, data);
    return false;
  }
  // The bounds are powers of two, exact in a double even for 64-bit signals.
  std::int64_t raw = 0;
  bool in_range = true;
  if (signal.is_signed) {
    const double half_range = std::ldexp(1.0, static_cast<int>(signal.length) - 1);
    const auto max_raw = static_cast<std::int64_t>(low_bits_mask(signal.length - 1));
    if (steps < -half_range) {
      raw = -max_raw - 1;
      in_range = false;
    } else if (steps >= half_range) {
      raw = max_raw;
      in_range = false;
    } else {
      raw = static_cast<std::int64_t>(steps);
    }
  } else {
    const double range = std::ldexp(1.0, static_cast<int>(signal.length));
    if (steps < 0) {
      raw = 0;
      in_range = false;
    } else if (steps >= range) {
      raw = static_cast<std::int64_t>(low_bits_mask(signal.length));
      in_range = false;
    } else {
      raw = static_cast<std::int64_t>(static_cast<std::uint64_t>(steps));
    }
  }
  encode_raw(signal, raw, data);
  return in_range;
}

CanFrame make_frame(const MessageDef& message) {
  CanFrame frame;
  frame.id = message.id;
  frame.extended = message.extended;
  frame.len = message.length;
  return frame;
}

}  // namespace lauv::can
