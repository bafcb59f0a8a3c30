#include "run_folder.h"

#include <ctime>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

namespace lauv::bridge {

std::string create_run_folder(const std::string& requested_dir) {
  std::string dir = requested_dir;
  if (dir.empty()) {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
    dir = fmt::format("runs/run-{}", stamp);
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create the run folder {}: {}", dir, ec.message()));
  return dir;
}

}  // namespace lauv::bridge
