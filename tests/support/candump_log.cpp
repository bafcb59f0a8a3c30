#include "candump_log.h"

#include <cstdlib>
#include <sstream>

#include "candump.h"
#include "test_files.h"

namespace lauv::test {

std::vector<CandumpLine> read_candump_log(const std::string& path) {
  std::vector<CandumpLine> out;
  std::istringstream in(read_file(path));
  for (std::string line; std::getline(in, line);) {
    can::CandumpLine parsed;
    std::string error;
    const can::CandumpLineKind kind = can::parse_candump_line(line, parsed, error);
    if (kind != can::CandumpLineKind::kFrame && kind != can::CandumpLineKind::kErrorFrame) continue;
    CandumpLine l;
    l.t_s = std::strtod(std::string(parsed.timestamp).c_str(), nullptr);
    l.interface = std::string(parsed.iface);
    l.id = parsed.frame.id;
    l.frame = parsed.frame;
    l.data_hex = std::string(parsed.frame_text.substr(parsed.frame_text.find('#') + 1));
    if (parsed.direction != 0) l.flag = std::string(1, parsed.direction);
    out.push_back(std::move(l));
  }
  return out;
}

}  // namespace lauv::test
