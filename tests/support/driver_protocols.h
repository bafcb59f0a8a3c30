// The on-board driver's side of the serial protocols, written from ../shared/protocols/
// and independent of firmware-shim (so a twin bug cannot hide in a shared codec): framing and
// checksums the end-to-end tests build requests with and check replies against.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lauv::test {

// LUCL (BROOM, SCRTv4): 0x2A, SIZE = payload + 1, CMD, payload, XOR of all | 0x80.
std::vector<std::uint8_t> lucl_frame(std::uint8_t cmd, const std::vector<std::uint8_t>& payload = {});
// Keller: CRC-16/MODBUS (0xA001 reflected, init 0xFFFF), sent high byte first.
std::uint16_t keller_crc(const std::string& bytes);
bool keller_crc_ok(const std::string& frame);
// 3DM-GX3: a 16-bit sum of every byte before the big-endian checksum at the end.
bool gx3_checksum_ok(const std::string& frame);
// A big-endian IEEE-754 float at byte i (Keller values, 3DM-GX3 fields).
float be_float(const std::string& bytes, std::size_t i);

}  // namespace lauv::test
