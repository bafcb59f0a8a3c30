#include "serial_traffic_log.h"

#include <fmt/format.h>

#include "log_text.h"
#include "time/clock.h"

namespace lauv::bridge {

std::string serial_traffic_line(double t_sim_s, double t_wall_s, bool from_driver, const std::uint8_t* data, std::size_t n) {
  std::string hex, ascii;
  for (std::size_t i = 0; i < n; ++i) {
    hex += fmt::format("{}{:02x}", i ? " " : "", data[i]);
    ascii += (data[i] >= 0x20 && data[i] < 0x7F) ? static_cast<char>(data[i]) : '.';
  }
  return fmt::format("{:11.6f} {:.6f} {} {:4d} {}  |{}|\n", t_sim_s, t_wall_s, from_driver ? "D>dev" : "dev>D", n, hex, ascii);
}

SerialTrafficLog::SerialTrafficLog(const std::string& path) : file_(path) {
  file_.rotate_at(traffic_log_rotation());
  file_.append_now("# t_sim[s] t_unix dir nbytes hex |ascii|  (D>dev = written by the on-board driver, dev>D = twin)\n");
}

void SerialTrafficLog::record(double t_sim_s, double t_wall_s, bool from_driver, const std::uint8_t* data, std::size_t n) {
  const std::string line = serial_traffic_line(t_sim_s, t_wall_s, from_driver, data, n);
  if (from_driver) {
    file_.append_now(line);
  } else {
    file_.append(line);
  }
}

std::string serial_decoded_line(double t_sim_s, double t_wall_s, bool from_driver, std::string_view text) {
  // The text quotes the driver's bytes: escaped, so one line stays one line of valid UTF-8.
  return fmt::format("{:11.6f} {:.6f} {} {}\n", t_sim_s, t_wall_s, from_driver ? "D>dev" : "dev>D", log_text(text));
}

SerialDecodedLog::SerialDecodedLog(const std::string& path) : file_(path) {
  file_.rotate_at(traffic_log_rotation());
  file_.append_now("# t_sim[s] t_unix dir text  (D>dev = what the twin understood of the driver's frame, dev>D = what it answered)\n");
}

void SerialDecodedLog::decoded(double t_sim_s, bool from_driver, std::string_view text) {
  const std::string line = serial_decoded_line(t_sim_s, wall_clock_ ? wall_clock_() : Clock::realtime_now_s(), from_driver, text);
  if (from_driver) {
    file_.append_now(line);
  } else {
    file_.append(line);
  }
}

}  // namespace lauv::bridge
