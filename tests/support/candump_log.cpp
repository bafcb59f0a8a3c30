#include "candump_log.h"

#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "test_files.h"

namespace lauv::test {

std::vector<CandumpLine> read_candump_log(const std::string& path) {
  std::vector<CandumpLine> out;
  std::istringstream in(read_file(path));
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string stamp, frame;
    CandumpLine l;
    if (!(fields >> stamp >> l.interface >> frame) || stamp.size() < 3 || stamp.front() != '(' || stamp.back() != ')') continue;
    const auto hash = frame.find('#');
    if (hash == std::string::npos || hash == 0) continue;
    char* end = nullptr;
    l.t_s = std::strtod(stamp.c_str() + 1, &end);
    if (end != stamp.c_str() + stamp.size() - 1) continue;
    l.id = static_cast<std::uint32_t>(std::strtoul(frame.substr(0, hash).c_str(), &end, 16));
    if (*end != '\0') continue;
    l.data_hex = frame.substr(hash + 1);
    fields >> l.flag;
    out.push_back(std::move(l));
  }
  return out;
}

}  // namespace lauv::test
