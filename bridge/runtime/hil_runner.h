// The daemon's loop: receive frames, let the twins react, step the physics, let the twins
// emit their frames at their own times, log everything, report status. One thread, one
// Asio io_context, virtual time paced by the Pacer.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <cstdint>
#include <deque>
#include <memory>
#include <queue>
#include <string>
#include <unordered_map>
#include <vector>

#include "can_twin.h"
#include "config/bridge_config.h"
#include "control/control_handler.h"
#include "control/control_server.h"
#include "faults/fault_engine.h"
#include "logging/run_logs.h"
#include "runtime/event_rate_limiter.h"
#include "runtime/serial_port_runtime.h"
#include "time/pacer.h"
#include "time/realtime_setup.h"  // issue 6 (timing): --rt
#include "timing/latency_histogram.h"
#include "timing/step_timing_recorder.h"  // issue 6 (timing)
#include "transport/socketcan_link.h"
#include "vehicle_simulation.h"

namespace lauv::bridge {

struct RunOptions {
  bool realtime = true;
  double duration_s = 0.0;  // 0: until SIGINT/SIGTERM
  bool quiet = false;
  std::string log_dir;      // empty: runs/run-<time>
  double status_period_s = 0.5;
  std::vector<std::string> scenario_files;  // fault scenarios (config/scenarios/*.yaml)
  std::string control_socket;  // empty: <run folder>/control.sock; "none": no control socket
  std::string control_tcp;     // "127.0.0.1:PORT" to listen on loopback TCP too (empty: no)
  RealtimeRequest rt;          // issue 6 (timing): --rt (SCHED_FIFO, mlockall), --rt-priority, --cpu
};

// Fast mode stamps its logs with this epoch + virtual time instead of the wall clock, so the
// same scenario and seed give byte-identical logs (2023-11-14T22:13:20Z).
inline constexpr double kFastModeEpoch_s = 1700000000.0;

struct BusCounters {
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_frames = 0;
  std::uint64_t unknown_from_obc = 0;  // an ID in the OBC's block that the DBC does not define
  std::uint64_t not_for_a_twin = 0;    // a DBC message no twin receives (another device's)
  std::uint64_t tx_queue_overflow = 0;   // frames not queued: kMaxQueuedFrames were waiting already
  std::uint64_t injections_clamped = 0;  // fault-injected frames beyond what the bus carries in a step
};

class HilRunner : public shim::FrameSink, public ControlHandler {
 public:
  HilRunner(BridgeConfig config, RunOptions options);
  ~HilRunner() override;
  // Runs until the duration or a signal; returns the process exit status.
  int run();

  void send(const can::CanFrame& frame, double t_send_s) override;  // FrameSink, for the twins
  // ControlHandler: the control socket's commands (runner_control.cpp).
  nlohmann::ordered_json handle(const std::string& command, const nlohmann::json& arguments) override;

 private:
  struct TimedFrame {
    double t_s;
    std::uint64_t sequence;
    can::CanFrame frame;
    bool faults_applied = false;
    double wall_rx_s = 0.0;  // received commands: the kernel's receive time  // already through the fault engine (delayed, injected)
    int fault_id = 0;
    const char* fault_action = nullptr;  // marked in faults.log when it is sent
    bool operator>(const TimedFrame& o) const { return t_s != o.t_s ? t_s > o.t_s : sequence > o.sequence; }
  };

  // Frames waiting to be sent (twins' frames at their times, faults' held frames): a bound on
  // memory, far above any real traffic (a 60 s delay fault on every twin frame fits).
  static constexpr std::size_t kMaxQueuedFrames = 1 << 17;
  void queue_egress(TimedFrame f);
  static constexpr int kMaxStepsPerWake = 16;
  static constexpr double kMaxWakeWork_s = 0.02;
  void build_twins();
  void build_serial_ports();
  std::vector<can_filter> receive_filters() const;
  void on_frame(const ReceivedCanFrame& rx);
  void route_command(const can::CanFrame& frame, double t_now, double wall_rx_s, shim::DeviceWorld& world);
  void build_faults();
  void transmit(const TimedFrame& f);  // queues it for flush_outgoing()
  void flush_outgoing();               // sends the queued frames in one batch, logs them
  double wall_now_s() const;  // CLOCK_REALTIME in real time; the fast-mode epoch + virtual time otherwise
  void step();
  void send_due(double t_limit_s);
  void wake();
  void schedule_wake();
  void print_status(bool final_line);
  std::string link_status() const;
  void write_summary();
  void report_log_write_failures();
  std::size_t reported_write_failures_ = 0;
  std::size_t reported_dropping_logs_ = 0;
  void stop(const std::string& why);
  void open_control();
  void set_paused(bool paused);
  nlohmann::ordered_json status_json() const;
  nlohmann::ordered_json timing_json() const;
  shim::DeviceWorld world();

  BridgeConfig config_;
  RunOptions options_;
  boost::asio::io_context io_;
  boost::asio::steady_timer timer_;
  boost::asio::signal_set signals_;
  can::Database dbc_;
  sim::VehicleSimulation simulation_;
  sim::ActuatorSetpoints setpoints_;
  std::unique_ptr<RunLogs> logs_;
  std::unique_ptr<EventRateLimiter> device_events_;  // the twins' and links' events, rate-limited
  std::unique_ptr<SocketCanLink> link_;  // only when CAN twins are wired
  std::vector<std::unique_ptr<SerialPortRuntime>> serial_ports_;
  double sim_time_s_ = 0.0;  // for the serial links' timestamps
  std::vector<std::unique_ptr<shim::CanDeviceTwin>> twins_;
  std::unordered_map<std::uint32_t, std::vector<shim::CanDeviceTwin*>> routes_;
  std::uint32_t obc_block_first_ = 0, obc_block_last_ = 0;
  std::deque<ReceivedCanFrame> ingress_;
  std::priority_queue<TimedFrame, std::vector<TimedFrame>, std::greater<>> egress_;
  std::priority_queue<TimedFrame, std::vector<TimedFrame>, std::greater<>> delayed_ingress_;  // by a delay fault
  std::unique_ptr<FaultMarkLog> fault_marks_;
  std::unique_ptr<FaultEngine> faults_;
  std::vector<FaultedFrame> faulted_scratch_;
  bool first_command_seen_ = false;
  bool first_serial_request_seen_ = false;
  std::uint64_t sequence_ = 0;
  std::size_t max_injected_per_step_ = 1;
  double step_wall_s_ = 0.0;
  std::vector<TimedFrame> outgoing_;
  std::vector<can::CanFrame> outgoing_frames_;
  std::vector<std::uint8_t> outgoing_sent_;  // the wall clock when the current step started  // the bus's capacity per step, in the shortest frames
  Pacer pacer_;
  long long steps_done_ = 0;
  double max_lateness_s_ = 0.0;
  // issue 6 (timing): step lateness, compute time, catch-up, overruns, missed deadlines,
  // frame send lateness, command-to-step latency; timing.json/csv at exit.
  StepTimingRecorder step_timing_{config_.simulation.step_s};
  RealtimeOutcome rt_outcome_;  // what --rt / --cpu applied, and what the OS refused
  void write_timing();
  double next_status_wall_s_ = 0.0;
  BusCounters bus_;
  std::unique_ptr<ControlServer> control_;
  bool paused_ = false;
  bool stopping_ = false;
  int exit_code_ = 0;
};

}  // namespace lauv::bridge
