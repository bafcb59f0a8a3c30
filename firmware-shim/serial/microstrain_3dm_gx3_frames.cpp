#include "microstrain_3dm_gx3_frames.h"

#include "big_endian.h"

namespace lauv::shim {

namespace {
void append_checksum(std::vector<std::uint8_t>& frame) { put_be16(frame, gx3_checksum(frame.data(), frame.size())); }
}  // namespace

std::uint16_t gx3_checksum(const std::uint8_t* data, std::size_t n) {
  unsigned sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += data[i];
  return static_cast<std::uint16_t>(sum & 0xFFFFu);
}

bool gx3_checksum_ok(const std::uint8_t* frame, std::size_t n) {
  if (n < 3) return false;
  const std::uint16_t sum = gx3_checksum(frame, n - 2);
  return frame[n - 2] == (sum >> 8) && frame[n - 1] == (sum & 0xFFu);
}

std::vector<std::uint8_t> gx3_firmware_reply(std::uint32_t firmware_version) {
  std::vector<std::uint8_t> f{gx3::kFirmwareVersion};
  put_be32(f, firmware_version);
  append_checksum(f);
  return f;
}

std::vector<std::uint8_t> gx3_eeprom_reply(std::uint8_t command, std::uint16_t word) {
  std::vector<std::uint8_t> f{command};
  put_be16(f, word);
  append_checksum(f);
  return f;
}

std::vector<std::uint8_t> gx3_cc_reply(const Gx3Measurement& m) {
  std::vector<std::uint8_t> f;
  f.reserve(gx3::kCcReplyBytes);
  f.push_back(gx3::kAccelRateMagOrientation);
  for (const float v : m.acceleration_g) put_be_float(f, v);
  for (const float v : m.angular_rate_rad_s) put_be_float(f, v);
  for (const float v : m.magnetic_field_G) put_be_float(f, v);
  for (const float v : m.orientation) put_be_float(f, v);
  put_be32(f, m.timer_ticks);
  append_checksum(f);
  return f;
}

std::vector<std::uint8_t> gx3_read_eeprom_request(std::uint16_t address) {
  std::vector<std::uint8_t> f{gx3::kReadEeprom, 0x00};
  put_be16(f, address);
  return f;
}

std::vector<std::uint8_t> gx3_write_eeprom_request(std::uint16_t address, std::uint16_t word) {
  std::vector<std::uint8_t> f{gx3::kWriteEeprom, 0xC1, 0x29, 0x00};
  put_be16(f, address);
  put_be16(f, word);
  return f;
}

std::vector<std::uint8_t> gx3_soft_reset_request() { return {gx3::kSoftReset, 0x9E, 0x3A}; }

}  // namespace lauv::shim
