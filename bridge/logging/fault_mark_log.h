// faults.log: every frame or byte chunk that a fault dropped, delayed, altered or injected,
// so an analysis of can.log knows what was real. One line each, candump -l syntax first
// (readable by the same tools), then what happened:
//   (1702450000.123456) vcan0 050#00112233 tx dropped fault=3:depth-drop t_sim=12.340
//   (1702450000.133456) vcan0 050#00112234 tx corrupted fault=4:bits was=050#00112233 t_sim=12.350
// Serial links use "serial:<device>" as the interface and hex bytes after '#'.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "can_frame.h"
#include "log_file.h"

namespace lauv::bridge {

class FaultMarkLog {
 public:
  explicit FaultMarkLog(const std::string& path);
  void can(double wall_s, double t_sim_s, const std::string& iface, const can::CanFrame& frame, bool to_onboard,
           std::string_view action, int fault_id, const std::string& fault_name, const can::CanFrame* original = nullptr);
  void serial(double wall_s, double t_sim_s, const std::string& device, const std::uint8_t* data, std::size_t n, bool to_onboard,
              std::string_view action, int fault_id, const std::string& fault_name);
  void flush() { file_.flush(); }
  void sync() { file_.sync(); }  // flush() and wait until the writer thread has written it
  std::uint64_t lines() const { return lines_; }

 private:
  LogFile file_;
  std::uint64_t lines_ = 0;
};

}  // namespace lauv::bridge
