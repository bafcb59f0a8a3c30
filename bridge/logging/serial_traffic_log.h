// Serial traffic as timestamped hex, in the format of the protocol captures:
// "  t_sim t_wall dir nbytes hex |ascii|" with dir D>dev (from the on-board driver) or
// dev>D (from the twin). Written at once: nothing the driver sent is lost on a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "log_file.h"

namespace lauv::bridge {

class SerialTrafficLog {
 public:
  explicit SerialTrafficLog(const std::string& path);
  void record(double t_sim_s, double t_wall_s, bool from_driver, const std::uint8_t* data, std::size_t n);
  void flush() { file_.flush(); }

 private:
  LogFile file_;
};

std::string serial_traffic_line(double t_sim_s, double t_wall_s, bool from_driver, const std::uint8_t* data, std::size_t n);

}  // namespace lauv::bridge
