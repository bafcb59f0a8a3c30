#include "fault_mark_log.h"

#include <fmt/format.h>

#include "candump.h"
#include "log_text.h"

namespace lauv::bridge {

FaultMarkLog::FaultMarkLog(const std::string& path) : file_(path) {}

void FaultMarkLog::can(double wall_s, double t_sim_s, const std::string& iface, const can::CanFrame& frame, bool to_onboard,
                       std::string_view action, int fault_id, const std::string& fault_name, const can::CanFrame* original) {
  std::string line;
  can::append_candump_line(can::candump_stamp_us(wall_s), iface, frame, 0, line);
  line += fmt::format(" {} {} fault={}:{}", to_onboard ? "tx" : "rx", action, fault_id, log_text(fault_name));
  if (original != nullptr) line += " was=" + can::candump_frame_text(*original);
  line += fmt::format(" t_sim={:.3f}\n", t_sim_s);
  file_.append(line);
  ++lines_;
}

void FaultMarkLog::serial(double wall_s, double t_sim_s, const std::string& device, const std::uint8_t* data, std::size_t n,
                          bool to_onboard, std::string_view action, int fault_id, const std::string& fault_name) {
  std::string hex;
  hex.reserve(2 * n);
  for (std::size_t i = 0; i < n; ++i) hex += fmt::format("{:02X}", data[i]);
  file_.append(fmt::format("{} serial:{} #{} {} {} fault={}:{} t_sim={:.3f}\n", can::candump_time(wall_s), device, hex,
                           to_onboard ? "tx" : "rx", action, fault_id, log_text(fault_name), t_sim_s));
  ++lines_;
}

}  // namespace lauv::bridge
