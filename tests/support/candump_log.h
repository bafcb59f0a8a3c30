// A run's can.log (candump -l: "(seconds.micros) IFACE ID#DATA [T|R]") read back by the tests,
// until can-defs has the one candump parser every reader links.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lauv::test {

struct CandumpLine {
  double t_s = 0.0;  // the stamp in parentheses
  std::string interface;
  std::uint32_t id = 0;
  std::string data_hex;  // after the '#', as written
  std::string flag;      // "T", "R" or "" (plain candump)
};

// Every line of the form above, in file order; other lines are skipped.
std::vector<CandumpLine> read_candump_log(const std::string& path);

}  // namespace lauv::test
