// The daemon's loop: one thread, one Asio io_context, one timer, one timeline, one world. The
// picture of who wakes when is above the class.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/bridge_config.h"
#include "config/world_config.h"
#include "control/control_handler.h"
#include "control/control_server.h"
#include "logging/private_folder.h"
#include "logging/world_logs.h"
#include "runtime/acoustic_exchange.h"
#include "runtime/behind_real_time.h"
#include "runtime/contact_watch.h"
#include "runtime/deadline_timer.h"
#include "runtime/solver_message_report.h"
#include "runtime/vehicle_runner.h"
#include "time/clock.h"
#include "time/clock_step_watch.h"
#include "time/realtime_setup.h"
#include "web/vehicle_feed.h"
#include "web/web_server.h"
#include "world_simulation.h"

namespace lauv::bridge {

struct RunOptions {
  bool realtime = true;
  double speedup = 1.0;     // real time: virtual seconds per wall second (--speedup)
  double duration_s = 0.0;  // 0: until SIGINT/SIGTERM
  bool quiet = false;
  std::string log_dir;      // empty: runs/run-<time>
  bool overwrite = false;   // --overwrite: a --log-dir holding an ended or crashed run is replaced
  std::string pcap_path;    // --pcap: can.log's frames as pcapng too (empty: none)
  double status_period_s = 0.5;
  std::vector<std::string> scenario_files;  // fault scenarios (config/scenarios/*.yaml)
  std::string control_socket;  // empty: <run folder>/control.sock; "none": no control socket
  std::string control_tcp;     // "127.0.0.1:PORT" to listen on loopback TCP too (empty: no)
  std::string web;             // --web [HOST:]PORT: the live view (empty: none)
  bool web_allow_remote = false;  // --web-allow-remote: a non-loopback --web address
  RealtimeRequest rt;          // --rt (SCHED_FIFO, mlockall), --rt-priority, --cpu
  // `lauv-hil replay`: recorded frames on the CAN bus of a world of one (null: none).
  std::shared_ptr<ReplaySchedule> replay;
};

// A scheduler over the vehicles' bus runtimes (each CAN bus, each serial port); every vehicle
// is a body of one ODE world (contacts between them), and their modems hear each other.
//
// Who wakes when (virtual time to the right; one step of the physics is dt_s, 10 ms):
//
//        t_k                        t_k+1                      t_k+2
//   ──────┼───────────────────────────┼──────────────────────────┼──────► virtual time
//  step   █ physics [t_k-1, t_k]:      █                          █
//         │ set-points from their      │                          │
//         │ arrival times inside it    │                          │
//  twins  ◆ truth of t_k published: each twin whose next_deadline_s() falls before t_k+1
//         │ runs its timers now (periodic frames, watchdogs, epochs): a frame due in
//         │ [t_k, t_k+1) is filled from the truth of t_k and queued at its own time
//  wire       ○    ○  ○        ○   ○     ○ the TimedQueues and the UART pacers send
//             │                           each output at its time (faults on the way)
//  input         ▼ a frame / bytes arrive (the link's handler, at once): ingress faults,
//                │ twin.receive(t_a) with the truth of t_k; its reply queued at t_a + the
//                │ device's latency; its set-point change holds from t_a (inside step k+1)
//  pacer  real time: the one timer sleeps to the earliest deadline (a step's end, a
//         departure, held input) and is re-armed after every wake and every input;
//         fast mode: the same wake, never sleeping: the clock jumps to the next step's
//         end, and everything due before the step after it leaves at once (input from
//         outside is taken between wakes).
//
// A wake: every step whose end has come (a catch-up after a late wake is bounded, so
// signals, links and control get their turn), then everything due by the horizon (real
// time: now; fast mode: the next step's end), then the timer again.
class HilRunner : public ControlHandler, public WebBackend {
 public:
  HilRunner(WorldConfig world, RunOptions options);
  HilRunner(BridgeConfig config, RunOptions options);  // a world of one (--config)
  ~HilRunner() override;
  // Runs until the duration or a signal; returns the process exit status.
  int run();

  // ControlHandler: the control socket's commands (runner_control.cpp).
  nlohmann::ordered_json handle(const std::string& command, const nlohmann::json& arguments, const std::string& origin) override;
  // WebBackend: the live view's messages (runner_web.cpp).
  std::string hello_message() override;
  std::string snapshot_message() override;

 private:
  // A catch-up yields to the other handlers (signals, links, control) every kMaxStepsPerWake
  // steps or kMaxWakeWork_s of work: the next wake is due at once and goes on.
  static constexpr int kMaxStepsPerWake = 16;
  static constexpr double kMaxWakeWork_s = 0.02;

  bool is_world() const { return !world_config_.file.empty(); }
  double step_s() const { return world_.step_s(); }
  double now_s() const { return static_cast<double>(steps_done_) * step_s(); }
  double next_step_end_s() const { return static_cast<double>(steps_done_ + 1) * step_s(); }
  double earliest_deadline_s() const;
  void deadlines_changed();
  void add_scenarios();
  void step();
  void after_physics(const std::vector<sim::WorldContact>& contacts, double t_s);
  void wake();
  void arm_next_wake();  // the pacer
  void run_due(double t_s);
  void flush_logs(bool run_over = false);
  void housekeeping();  // log flushes, write-failure reports, the status line
  void stop(const std::string& why);
  void on_clock_step();
  void note_lateness(double late_s);
  void event_all(double t_s, const std::string& kind, const std::string& detail);
  void warn_all(const std::string& kind, const std::string& what);
  void set_paused(bool paused);
  void open_control();
  // runner_web.cpp: the live view (--web).
  void open_web();
  void arm_web_timer();
  void close_web();
  void feed_web(double t_s);
  std::string web_message(bool take);
  nlohmann::ordered_json web_status_json() const;  // null without --web
  void check_output_paths() const;                          // run_paths.cpp
  std::string pcap_path_of(const std::string& vehicle) const;
  std::optional<std::string> claim_tty_folders();
  WorldRunInfo run_info() const;

  // run_report.cpp: what the run says about itself.
  void print_status(bool final_line);
  void write_summaries();
  void report_log_write_failures();

  // runner_control.cpp: one handler per control command (control_commands() has their help).
  using CommandHandler = nlohmann::ordered_json (HilRunner::*)(const nlohmann::json& arguments);
  struct ControlCommandEntry {
    const char* name;
    CommandHandler handler;
  };
  static const std::vector<ControlCommandEntry>& command_table();
  static void check_command_table();  // std::logic_error when it and control_commands() differ
  VehicleRunner& vehicle_for(const nlohmann::json& arguments);  // ControlError naming the vehicles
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

  WorldConfig world_config_;
  RunOptions options_;
  boost::asio::io_context io_;
  Clock clock_;
  DeadlineTimer timer_;
  boost::asio::signal_set signals_;
  ClockStepWatch clock_step_watch_;
  std::string folder_;  // the run folder (a world: each vehicle in its own folder under it)
  std::unique_ptr<PidMarker> run_marker_;                // folder_/run.lock while the run lives
  std::vector<std::unique_ptr<PidMarker>> tty_claims_;   // each pty folder's lauv-hil.pid
  sim::WorldSimulation world_;
  std::vector<std::unique_ptr<VehicleRunner>> vehicles_;
  std::unique_ptr<WorldLogs> world_logs_;  // a world: world.csv, world-events.jsonl
  ContactWatch contacts_;
  AcousticExchange acoustics_{nullptr};
  SolverMessageReport solver_messages_;
  std::unique_ptr<ControlServer> control_;
  std::string request_origin_;  // who sent the control request being handled
  std::unique_ptr<WebServer> web_;
  std::vector<std::unique_ptr<VehicleFeed>> web_feeds_;  // one per vehicle, with --web
  std::unique_ptr<boost::asio::steady_timer> web_timer_;
  std::uint64_t web_updates_ = 0;
  nlohmann::ordered_json web_scenarios_;  // the shipped scenarios, read when the web view opens
  RealtimeOutcome rt_outcome_;  // what --rt / --cpu applied, and what the OS refused
  long long steps_done_ = 0;
  double max_lateness_s_ = 0.0;
  std::int64_t next_status_ns_ = 0;
  BehindRealTime behind_;  // on CLOCK_MONOTONIC: a clock step neither stops nor floods the status line
  std::size_t reported_write_failures_ = 0;
  std::size_t reported_dropping_logs_ = 0;
  bool running_ = false;
  bool paused_ = false;
  bool fast_wake_posted_ = false;  // fast mode: the next wake is queued on io_ already
  bool stopping_ = false;
  int exit_code_ = 0;  // kExitOk until the run ends otherwise
};

}  // namespace lauv::bridge
