// Serial traffic as timestamped hex, in the format of the protocol captures:
// "  t_sim t_wall dir nbytes hex |ascii|" with dir D>dev (from the on-board driver) or
// dev>D (from the twin). Written at once: nothing the driver sent is lost on a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "log_file.h"
#include "serial_twin.h"  // shim::DecodedSink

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

// The twin's decoded event lines next to the hex log (serial-<device>.decoded.log):
// "  t_sim t_wall dir text", same clocks and columns as the traffic log. t_sim is the
// twin's: when a request took effect, when a reply starts sending; t_wall is CLOCK_REALTIME
// when the twin reported it. Flushed like the traffic log: what the driver sent (and why it
// was rejected) at once, the twin's answers with the next flush.
class SerialDecodedLog : public shim::DecodedSink {
 public:
  explicit SerialDecodedLog(const std::string& path);
  void decoded(double t_sim_s, bool from_driver, std::string_view text) override;
  void set_wall_clock(std::function<double()> wall_clock) { wall_clock_ = std::move(wall_clock); }
  void flush() { file_.flush(); }

 private:
  LogFile file_;
  std::function<double()> wall_clock_;  // empty: CLOCK_REALTIME
};

std::string serial_decoded_line(double t_sim_s, double t_wall_s, bool from_driver, std::string_view text);

}  // namespace lauv::bridge
