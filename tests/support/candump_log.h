// A run's can.log (candump -l: "(seconds.micros) IFACE ID#DATA [T|R]") read back by the tests
// through can-defs' candump parser, with the stamp as seconds.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "can_frame.h"

namespace lauv::test {

struct CandumpLine {
  double t_s = 0.0;  // the stamp in parentheses
  std::string interface;
  std::uint32_t id = 0;
  std::string data_hex;  // after the '#', as written
  std::string flag;      // "T", "R" or "" (plain candump)
  can::CanFrame frame;   // the frame itself (id, length, bytes)
};

// Every frame line (error frames included), in file order; other lines are skipped.
std::vector<CandumpLine> read_candump_log(const std::string& path);

}  // namespace lauv::test
