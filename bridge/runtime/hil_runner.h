// The daemon's loop: one thread, one Asio io_context, one timeline. A scheduler over the
// bus runtimes (the CAN bus, each serial port): input is handled by the runtimes when it
// arrives; the loop's one timer is armed to the earliest deadline (the next physics step,
// a frame's or a byte block's departure, held input), in real time paced by the Clock, in
// fast mode popped without waiting.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config/bridge_config.h"
#include "control/control_handler.h"
#include "control/control_server.h"
#include "faults/fault_engine.h"
#include "logging/fault_mark_log.h"
#include "logging/run_logs.h"
#include "runtime/bus_runtime.h"
#include "runtime/can_bus_runtime.h"
#include "runtime/deadline_timer.h"
#include "runtime/event_rate_limiter.h"
#include "runtime/serial_port_runtime.h"
#include "runtime/setpoint_timeline.h"
#include "time/clock.h"
#include "time/realtime_setup.h"
#include "timing/step_timing_recorder.h"
#include "vehicle_simulation.h"

namespace lauv::bridge {

struct RunOptions {
  bool realtime = true;
  double speedup = 1.0;     // real time: virtual seconds per wall second (--speedup)
  double duration_s = 0.0;  // 0: until SIGINT/SIGTERM
  bool quiet = false;
  std::string log_dir;      // empty: runs/run-<time>
  std::string pcap_path;    // --pcap: can.log's frames as pcapng too (empty: none)
  double status_period_s = 0.5;
  std::vector<std::string> scenario_files;  // fault scenarios (config/scenarios/*.yaml)
  std::string control_socket;  // empty: <run folder>/control.sock; "none": no control socket
  std::string control_tcp;     // "127.0.0.1:PORT" to listen on loopback TCP too (empty: no)
  RealtimeRequest rt;          // --rt (SCHED_FIFO, mlockall), --rt-priority, --cpu
};

class HilRunner : public ControlHandler, public DeviceWorldSource {
 public:
  HilRunner(BridgeConfig config, RunOptions options);
  ~HilRunner() override;
  // Runs until the duration or a signal; returns the process exit status.
  int run();

  // ControlHandler: the control socket's commands (runner_control.cpp).
  nlohmann::ordered_json handle(const std::string& command, const nlohmann::json& arguments) override;
  // DeviceWorldSource, for the runtimes.
  shim::DeviceWorld world_for(const std::string& device) override;
  void input_taken(double t_s) override;
  void deadlines_changed() override;

 private:
  // A catch-up yields to the other handlers (signals, links, control) every kMaxStepsPerWake
  // steps or kMaxWakeWork_s of work: the next wake is due at once and goes on.
  static constexpr int kMaxStepsPerWake = 16;
  static constexpr double kMaxWakeWork_s = 0.02;

  void build_faults();
  double next_step_end_s() const { return static_cast<double>(steps_done_ + 1) * config_.simulation.step_s; }
  double earliest_deadline_s() const;
  void step();
  void wake();
  void run_fast();
  void run_due(double t_s);
  void flush_logs();
  void housekeeping();  // log flushes, write-failure reports, the status line
  void stop(const std::string& why);
  void set_paused(bool paused);
  void open_control();

  // run_report.cpp: what the run says about itself.
  void print_status(bool final_line);
  std::string link_status(const StatusTotals& totals) const;
  StatusTotals totals() const;
  void write_summary();
  void write_timing();
  void report_log_write_failures();
  nlohmann::ordered_json status_json() const;
  nlohmann::ordered_json timing_json() const;

  // runner_control.cpp: one handler per control command (control_commands() has their help).
  using CommandHandler = nlohmann::ordered_json (HilRunner::*)(const nlohmann::json& arguments);
  struct ControlCommandEntry {
    const char* name;
    CommandHandler handler;
  };
  static const std::vector<ControlCommandEntry>& command_table();
  static void check_command_table();  // std::logic_error when it and control_commands() differ
  nlohmann::ordered_json cmd_status(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_timing(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_devices(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_links(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_faults(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_add_fault(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_clear_fault(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_pause(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_resume(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_set(const nlohmann::json& arguments);

  BridgeConfig config_;
  RunOptions options_;
  boost::asio::io_context io_;
  Clock clock_;
  DeadlineTimer timer_;
  boost::asio::signal_set signals_;
  can::Database dbc_;
  sim::VehicleSimulation simulation_;
  sim::ActuatorSetpoints setpoints_;  // the latest, as the twins commanded them
  SetpointTimeline setpoint_timeline_;
  std::unique_ptr<RunLogs> logs_;
  std::unique_ptr<EventRateLimiter> device_events_;  // the twins' and links' events, rate-limited
  std::unique_ptr<FaultMarkLog> fault_marks_;
  StepTimingRecorder step_timing_{config_.simulation.step_s};
  std::unique_ptr<RuntimeContext> context_;
  CanBusRuntime* can_ = nullptr;  // in runtimes_, when CAN twins are wired
  std::vector<std::unique_ptr<BusRuntime>> runtimes_;
  std::unique_ptr<FaultEngine> faults_;
  std::unique_ptr<ControlServer> control_;
  RealtimeOutcome rt_outcome_;  // what --rt / --cpu applied, and what the OS refused
  long long steps_done_ = 0;
  double max_lateness_s_ = 0.0;
  double next_status_wall_s_ = 0.0;
  std::size_t reported_write_failures_ = 0;
  std::size_t reported_dropping_logs_ = 0;
  bool running_ = false;
  bool paused_ = false;
  bool stopping_ = false;
  int exit_code_ = 0;
};

}  // namespace lauv::bridge
