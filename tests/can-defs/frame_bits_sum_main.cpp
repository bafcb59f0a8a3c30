// Reads a candump -L log (or a run's can.log) and prints "FRAMES BITS": the data frames and
// their exact bits on the wire (can::wire_bits), to compare with can-utils' canbusload -e over
// the same frames. With --each, one line per frame instead: "STAMP ID BITS DIRECTION".
#include <fstream>
#include <iostream>
#include <string>

#include "candump.h"
#include "frame_bits.h"

int main(int argc, char** argv) {
  const bool each = argc == 3 && std::string(argv[1]) == "--each";
  if (argc != 2 && !each) {
    std::cerr << "usage: frame_bits_sum [--each] CANDUMP_LOG\n";
    return 2;
  }
  const char* path = argv[argc - 1];
  std::ifstream in(path);
  if (!in) {
    std::cerr << "frame_bits_sum: cannot read " << path << "\n";
    return 1;
  }
  long long frames = 0, bits = 0;
  std::string line, error;
  lauv::can::CandumpLine parsed;
  for (int n = 1; std::getline(in, line); ++n) {
    switch (lauv::can::parse_candump_line(line, parsed, error)) {
      case lauv::can::CandumpLineKind::kFrame: {
        ++frames;
        const int frame_bits = lauv::can::wire_bits(parsed.frame).total_bits;
        bits += frame_bits;
        if (each)
          std::cout << parsed.timestamp << " " << std::hex << parsed.frame.id << std::dec << " " << frame_bits << " "
                    << (parsed.direction != 0 ? parsed.direction : '-') << "\n";
        break;
      }
      case lauv::can::CandumpLineKind::kBlank:
        break;
      default:
        std::cerr << path << ":" << n << ": not a data frame: " << line << (error.empty() ? "" : " (" + error + ")") << "\n";
        return 1;
    }
  }
  if (!each) std::cout << frames << " " << bits << "\n";
  return 0;
}
