// MicroStrain 3DM-GX3-25 single-byte protocol: command bytes and the device's reply frames.
// Replies start with the command byte and end in a 16-bit wrapping sum of all bytes before
// it, MSB first; every multi-byte field is big-endian, floats are IEEE-754 single.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lauv::shim {

namespace gx3 {
inline constexpr std::uint8_t kFirmwareVersion = 0xE9;  // E9 -> 7 bytes
inline constexpr std::uint8_t kReadEeprom = 0xE5;       // E5 00 AH AL -> 5 bytes
inline constexpr std::uint8_t kWriteEeprom = 0xE4;      // E4 C1 29 00 AH AL VH VL -> 5 bytes
inline constexpr std::uint8_t kSoftReset = 0xFE;        // FE 9E 3A -> nothing
inline constexpr std::uint8_t kAccelRateMagOrientation = 0xCC;  // CC -> 79 bytes

inline constexpr std::size_t kFirmwareReplyBytes = 7;
inline constexpr std::size_t kEepromReplyBytes = 5;
inline constexpr std::size_t kCcReplyBytes = 79;

inline constexpr double kTimerTicksPerSecond = 62500.0;  // 16 us ticks
inline constexpr std::uint16_t kHardIronEepromBase = 0x0400;   // axis k: low word at +4k, high word at +4k+2
}  // namespace gx3

// One 0xCC measurement in the device's units and frames (sensor axes x fwd, y right, z down).
struct Gx3Measurement {
  std::array<float, 3> acceleration_g{};     // specific force: level at rest (0, 0, -1)
  std::array<float, 3> angular_rate_rad_s{};
  std::array<float, 3> magnetic_field_G{};
  std::array<float, 9> orientation{};        // M, row-major, v_sensor = M v_NED
  std::uint32_t timer_ticks = 0;
};

std::uint16_t gx3_checksum(const std::uint8_t* data, std::size_t n);
// True when the last two bytes of frame[0, n) are the checksum of the rest.
bool gx3_checksum_ok(const std::uint8_t* frame, std::size_t n);

std::vector<std::uint8_t> gx3_firmware_reply(std::uint32_t firmware_version);
// Replies to E5 (the word read) and E4 (the word now stored): command, word, checksum.
std::vector<std::uint8_t> gx3_eeprom_reply(std::uint8_t command, std::uint16_t word);
std::vector<std::uint8_t> gx3_cc_reply(const Gx3Measurement& m);

// Requests as DUNE writes them.
std::vector<std::uint8_t> gx3_read_eeprom_request(std::uint16_t address);
std::vector<std::uint8_t> gx3_write_eeprom_request(std::uint16_t address, std::uint16_t word);
std::vector<std::uint8_t> gx3_soft_reset_request();

}  // namespace lauv::shim
