#include "frame_bits.h"

#include <algorithm>
#include <array>

namespace lauv::can {

namespace {

// The unstuffed bits from SOF to the end of the CRC: at most 1 + 32 + 6 + 64 + 15 = 118.
class BitSequence {
 public:
  void push(std::uint32_t value, int width) {
    for (int i = width - 1; i >= 0; --i) bits_[n_++] = static_cast<std::uint8_t>((value >> i) & 1u);
  }
  const std::uint8_t* data() const { return bits_.data(); }
  std::size_t size() const { return n_; }

 private:
  std::array<std::uint8_t, 128> bits_{};
  std::size_t n_ = 0;
};

// One bit through the CRC-15 register.
std::uint16_t crc15_step(std::uint16_t crc, bool bit) {
  const bool next = bit != (((crc >> 14) & 1u) != 0);
  crc = static_cast<std::uint16_t>((crc << 1) & 0x7FFFu);
  return next ? static_cast<std::uint16_t>(crc ^ 0x4599u) : crc;
}

}  // namespace

std::uint16_t crc15_of_bits(const std::uint8_t* bits, std::size_t n) {
  std::uint16_t crc = 0;
  for (std::size_t i = 0; i < n; ++i) crc = crc15_step(crc, (bits[i] & 1u) != 0);
  return crc;
}

std::uint16_t crc15_of_bytes(const std::uint8_t* bytes, std::size_t n) {
  std::uint16_t crc = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (int b = 7; b >= 0; --b) crc = crc15_step(crc, ((bytes[i] >> b) & 1u) != 0);
  return crc;
}

std::uint64_t arbitration_key(const CanFrame& frame) {
  // 32 bits in wire order: 11 base ID bits, bit 12, IDE, then (extended only) 18 + RTR.
  if (frame.extended) {
    const std::uint64_t base = (frame.id >> 18) & 0x7FFu, extension = frame.id & 0x3FFFFu;
    return base << 21 | std::uint64_t{1} << 20 | std::uint64_t{1} << 19 | extension << 1 | (frame.remote ? 1u : 0u);
  }
  return static_cast<std::uint64_t>(frame.id & 0x7FFu) << 21 | (frame.remote ? std::uint64_t{1} << 20 : 0u);
}

WireBits wire_bits(const CanFrame& frame) {
  BitSequence s;
  s.push(0, 1);  // SOF, dominant
  if (frame.extended) {
    s.push((frame.id >> 18) & 0x7FFu, 11);  // base identifier
    s.push(1, 1);                            // SRR, recessive
    s.push(1, 1);                            // IDE, recessive: extended
    s.push(frame.id & 0x3FFFFu, 18);         // identifier extension
    s.push(frame.remote ? 1 : 0, 1);         // RTR
    s.push(0, 2);                            // r1, r0: dominant
  } else {
    s.push(frame.id & 0x7FFu, 11);
    s.push(frame.remote ? 1 : 0, 1);  // RTR
    s.push(0, 2);                     // IDE dominant (standard), r0
  }
  const int dlc = std::min<int>(frame.len, 8);
  s.push(static_cast<std::uint32_t>(dlc), 4);
  if (!frame.remote)
    for (int i = 0; i < dlc; ++i) s.push(frame.data[static_cast<std::size_t>(i)], 8);
  WireBits w;
  w.crc15 = crc15_of_bits(s.data(), s.size());
  s.push(w.crc15, 15);
  w.unstuffed_bits = static_cast<int>(s.size());
  // Stuffing: a run of five equal bits gets one of the other value, which starts the next run.
  int run = 0;
  std::uint8_t last = 2;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::uint8_t bit = s.data()[i];
    run = bit == last ? run + 1 : 1;
    last = bit;
    if (run == 5) {
      ++w.stuff_bits;
      last = static_cast<std::uint8_t>(1u - bit);
      run = 1;
    }
  }
  w.total_bits = w.unstuffed_bits + w.stuff_bits + kTrailerBits;
  return w;
}

int bits_before_error(const CanFrame& frame, bool crc_error) {
  const WireBits w = wire_bits(frame);
  if (crc_error) return w.unstuffed_bits + w.stuff_bits + 3;  // through the CRC and ACK delimiters
  // SOF, arbitration and control fields: 19 bits standard, 39 extended.
  const int header = frame.extended ? 39 : 19;
  return header + (w.stuff_bits * header + w.unstuffed_bits / 2) / w.unstuffed_bits;
}

}  // namespace lauv::can
