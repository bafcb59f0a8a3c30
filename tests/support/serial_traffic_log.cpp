#include "serial_traffic_log.h"

#include <sstream>
#include <stdexcept>

#include "child_process.h"

namespace lauv::test {

std::vector<SerialLogBlock> load_serial_log(const std::string& path) {
  std::istringstream in(read_file(path));
  std::vector<SerialLogBlock> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    SerialLogBlock b;
    std::string dir;
    std::size_t n = 0;
    if (!(fields >> b.t_sim_s >> b.t_wall_s >> dir >> n) || (dir != "D>dev" && dir != "dev>D"))
      throw std::runtime_error(path + ":" + std::to_string(number) + ": not a serial traffic line: " + line);
    b.from_device = dir == "dev>D";
    for (std::size_t i = 0; i < n; ++i) {
      std::string hex;
      if (!(fields >> hex) || hex.size() != 2)
        throw std::runtime_error(path + ":" + std::to_string(number) + ": fewer than " + std::to_string(n) + " hex bytes");
      b.bytes.push_back(static_cast<char>(std::stoi(hex, nullptr, 16)));
    }
    out.push_back(std::move(b));
  }
  return out;
}

SimStampedBytes serial_stream(const std::vector<SerialLogBlock>& blocks, bool from_device) {
  SimStampedBytes s;
  for (const auto& b : blocks) {
    if (b.from_device != from_device) continue;
    s.bytes += b.bytes;
    s.t_sim_s.insert(s.t_sim_s.end(), b.bytes.size(), b.t_sim_s);
  }
  return s;
}

}  // namespace lauv::test
