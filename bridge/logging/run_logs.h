// The logs of a run: every CAN frame in and out (candump -l format, can.log), the
// vehicle's truth at every step with both clocks (truth.csv), and events as JSON lines
// (events.jsonl: boot, watchdog, clamps, bad frames, link changes).
#pragma once

#include <string>

#include "can_frame.h"
#include "can_twin.h"
#include "log_file.h"
#include "vehicle_simulation.h"

namespace lauv::bridge {

class RunLogs : public shim::EventSink {
 public:
  explicit RunLogs(const std::string& folder);

  // wall_time_s: CLOCK_REALTIME seconds (kernel receive timestamp where there is one).
  void can_frame(double wall_time_s, const std::string& iface, const can::CanFrame& frame, bool received);
  void truth(double sim_time_s, double wall_time_s, const sim::VehicleState& s, const sim::ActuatorState& a);
  void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) override;
  void set_wall_time(double wall_time_s) { wall_now_s_ = wall_time_s; }
  void flush();
  const std::string& folder() const { return folder_; }

 private:
  std::string folder_;
  LogFile can_;
  LogFile truth_;
  LogFile events_;
  double wall_now_s_ = 0.0;
};

// candump -l line: "(1702450000.123456) vcan0 123#DEADBEEF\n"
std::string candump_line(double wall_time_s, const std::string& iface, const can::CanFrame& frame);
// Its timestamp: "(1702450000.123456)".
std::string candump_time(double wall_time_s);

}  // namespace lauv::bridge
