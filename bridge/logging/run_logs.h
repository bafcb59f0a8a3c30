// The logs of a run: every CAN frame in and out (candump -l format with candump's direction
// flag, can.log; with --pcap also a pcapng capture), the vehicle's truth at every step with
// both clocks (truth.csv), and events as JSON lines (events.jsonl: boot, watchdog, clamps,
// bad frames, link changes).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "can_frame.h"
#include "can_pcap_log.h"
#include "can_twin.h"
#include "log_file.h"
#include "vehicle_simulation.h"

namespace lauv::bridge {

// How far (in stamps) a frame may reach can.log behind a later one and still be put in its
// place (StampOrderWindow): received frames come in up to a loop stall after their kernel stamp.
inline constexpr std::int64_t kCanLogReorderWindow_us = 1'000'000;

// What a live view (run --web) sees of a vehicle's frames and events as they are logged. Called
// on the loop's thread, in the logging path: it must be quick and never block.
class LiveLogTap {
 public:
  virtual ~LiveLogTap() = default;
  virtual void can_frame(double wall_time_s, const can::CanFrame& frame, bool received, double sim_time_s) = 0;
  virtual void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) = 0;
  virtual void measured(double t_s, const std::string& device, const char* quantity, double value) = 0;
};

class RunLogs : public shim::EventSink {
 public:
  explicit RunLogs(const std::string& folder);

  // wall_time_s: CLOCK_REALTIME seconds (kernel receive timestamp where there is one).
  // received: from the bus (" R" in can.log), else sent by the bridge (" T").
  // sim_time_s: the same instant's virtual time (the --pcap capture carries both).
  void can_frame(double wall_time_s, const std::string& iface, const can::CanFrame& frame, bool received, double sim_time_s);
  // `run --pcap FILE`: every frame of can.log, in its order, to a pcapng capture too (throws
  // "cannot write FILE: why").
  void open_pcap(const std::string& path);
  void truth(double sim_time_s, double wall_time_s, const sim::VehicleState& s, const sim::ActuatorState& a);
  void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) override;
  void measured(double t_s, const std::string& device, const char* quantity, double value) override {
    if (tap_ != nullptr) tap_->measured(t_s, device, quantity, value);
  }
  // The wall time an event carries, from its virtual time (real time: CLOCK_REALTIME now;
  // fast mode: the fixed epoch + t_sim). Unset: CLOCK_REALTIME.
  void set_wall_clock(std::function<double(double t_sim_s)> wall_clock) { wall_clock_ = std::move(wall_clock); }
  // The live view's tap (null: none, the default).
  void set_live_tap(LiveLogTap* tap) { tap_ = tap; }
  // Hands the staged lines to the writer thread.
  void flush();
  // Hands over, writes can.log's held lines and waits until everything handed to the writer
  // thread so far (by any log) is written: the end of a run.
  void sync();
  // The logs' files, for their write-failure and drop counters.
  const LogFile& can_file() const { return can_; }
  const LogFile& truth_file() const { return truth_; }
  const LogFile& events_file() const { return events_; }
  const CanPcapLog* pcap() const { return pcap_.get(); }  // null without --pcap
  const std::string& folder() const { return folder_; }

 private:
  std::string folder_;
  LogFile can_;
  LogFile truth_;
  LogFile events_;
  std::unique_ptr<CanPcapLog> pcap_;
  std::function<double(double)> wall_clock_;
  LiveLogTap* tap_ = nullptr;
  std::string line_;  // the loop's scratch for one can.log line
};

}  // namespace lauv::bridge
