// Reads a candump -L log and prints "FRAMES BITS": the data frames and their exact bits on the
// wire (can::wire_bits), to compare with can-utils' canbusload -e over the same frames.
#include <fstream>
#include <iostream>
#include <string>

#include "candump.h"
#include "frame_bits.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: frame_bits_sum CANDUMP_LOG\n";
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::cerr << "frame_bits_sum: cannot read " << argv[1] << "\n";
    return 1;
  }
  long long frames = 0, bits = 0;
  std::string line, error;
  lauv::can::CandumpLine parsed;
  for (int n = 1; std::getline(in, line); ++n) {
    switch (lauv::can::parse_candump_line(line, parsed, error)) {
      case lauv::can::CandumpLineKind::kFrame:
        ++frames;
        bits += lauv::can::wire_bits(parsed.frame).total_bits;
        break;
      case lauv::can::CandumpLineKind::kBlank:
        break;
      default:
        std::cerr << argv[1] << ":" << n << ": not a data frame: " << line << (error.empty() ? "" : " (" + error + ")") << "\n";
        return 1;
    }
  }
  std::cout << frames << " " << bits << "\n";
  return 0;
}
