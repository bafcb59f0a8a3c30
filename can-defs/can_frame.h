// A classic CAN 2.0 frame as the bridge, the twins and the tools pass it around.
#pragma once

#include <array>
#include <cstdint>

namespace lauv::can {

struct CanFrame {
  std::uint32_t id = 0;   // 11-bit (or 29-bit when extended)
  std::uint8_t len = 0;   // data length, 0..8
  bool extended = false;
  bool remote = false;
  // An error frame as SocketCAN reports one (CAN_ERR_FLAG): id holds the error classes,
  // data[0..7] their details (can_error_frame.h); len 8, extended.
  bool error = false;
  std::array<std::uint8_t, 8> data{};
};

}  // namespace lauv::can
