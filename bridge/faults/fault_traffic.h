// What passes through the faults on a link: CAN frames with the time they go, serial byte
// chunks with theirs.
#pragma once

#include <cstdint>
#include <vector>

#include "can_frame.h"

namespace lauv::bridge {

// A frame the faults let through, made, or held, and when it goes. `action` (if any) is
// marked in faults.log when it is really sent.
struct FaultedFrame {
  can::CanFrame frame;
  double t_s = 0.0;
  int fault_id = 0;
  const char* action = nullptr;
};

struct ByteChunk {
  std::vector<std::uint8_t> bytes;
  double t_s = 0.0;
};

}  // namespace lauv::bridge
