// Keller bus checksum: CRC-16 with the Modbus parameters (poly 0x8005 reflected = 0xA001,
// init 0xFFFF, no final XOR), but sent high byte first, the opposite of Modbus RTU.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lauv::shim {

std::uint16_t keller_crc16(const std::uint8_t* data, std::size_t n);

// True when the last two bytes of frame[0, n) are the CRC (high byte first) of the rest.
bool keller_crc_ok(const std::uint8_t* frame, std::size_t n);

// Appends CRC_H CRC_L over everything already in the frame.
void append_keller_crc(std::vector<std::uint8_t>& frame);

}  // namespace lauv::shim
