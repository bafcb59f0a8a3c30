// One vehicle of a run: its config, its body in the world's physics, its twins on its buses
// (the bus runtimes), its faults, its logs (its own run folder) and what it reports. The
// world's loop (HilRunner) owns time and the physics step; a vehicle takes part in each
// step in two halves (begin_step: faults, budgets, its actuators and model; end_step: its
// twins sample the new truth) and answers the control commands aimed at it.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "config/bridge_config.h"
#include "faults/fault_engine.h"
#include "faults/fault_spec.h"
#include "logging/fault_mark_log.h"
#include "logging/run_logs.h"
#include "acoustic_node.h"
#include "runtime/bus_runtime.h"
#include "runtime/can_bus_runtime.h"
#include "runtime/event_rate_limiter.h"
#include "runtime/setpoint_timeline.h"
#include "time/clock.h"
#include "time/realtime_setup.h"
#include "timing/step_timing_recorder.h"
#include "world_simulation.h"

namespace lauv::bridge {

struct RunOptions;

// What the world's loop knows, for a vehicle's reports.
struct WorldRunInfo {
  bool realtime = true;
  double speedup = 1.0;
  bool paused = false;
  long long steps = 0;
  double max_lateness_s = 0.0;
  std::uint64_t clock_steps = 0;  // CLOCK_REALTIME set during the run (date -s, NTP steps)
  std::uint64_t behind_warnings = 0;  // times the loop was told to be kBehindWarning_s behind real time
  RealtimeOutcome rt;
};

class VehicleRunner : public DeviceWorldSource {
 public:
  // index: the vehicle's body in `world` (already added). folder: its run folder (created).
  // pcap_path: its CAN frames as pcapng too (empty: none). deadlines_changed: the world's
  // scheduler, told when a handler moved this vehicle's deadlines.
  VehicleRunner(std::string name, BridgeConfig config, boost::asio::io_context& io, Clock& clock,
                sim::WorldSimulation& world, std::size_t index, const std::string& folder, const std::string& pcap_path,
                std::function<void()> deadlines_changed);
  ~VehicleRunner() override;

  const std::string& name() const { return name_; }
  const BridgeConfig& config() const { return config_; }
  const sim::VehicleSimulation& simulation() const { return world_.vehicle(index_); }
  sim::VehicleSimulation& simulation() { return world_.vehicle(index_); }
  RunLogs& logs() { return *logs_; }
  const RunLogs& logs() const { return *logs_; }
  StepTimingRecorder& step_timing() { return step_timing_; }
  FaultEngine& faults() { return *faults_; }
  const can::Database& dbc() const { return dbc_; }
  const CanBusRuntime* can() const { return can_; }
  const sim::ActuatorSetpoints& setpoints() const { return setpoints_; }  // the latest the twins commanded

  // Arms the faults of these scenario files, and the faults given (a world file's).
  void add_scenarios(const std::vector<std::string>& files);
  void add_fault(const FaultSpec& fault, const std::string& file);

  // `lauv-hil replay`: the schedule's frames on this vehicle's CAN bus (std::invalid_argument
  // when the run has no CAN bus).
  void set_replay(std::shared_ptr<ReplaySchedule> schedule);

  std::optional<std::string> open();
  void start(bool quiet, bool realtime);
  void power_on(double step_s);
  void close();

  // The step [t_start, t_end): faults and budgets, then this vehicle's half of the physics
  // (throws sim::DivergedError); after the world's step, the twins sample the new truth.
  void begin_step(double t_start, double t_end);
  void end_step(double dt_s);
  double earliest_deadline_s() const;  // of the bus runtimes
  void run_due(double t_s);
  void flush_logs(bool run_over = false);  // run_over: the runtimes' held lines too

  // The acoustic world: the other vehicles' modems (set by the world each step), this
  // vehicle's modems (for the peers list and the pings between vehicles).
  void set_acoustic_peers(std::vector<shim::AcousticPeer> peers) { peers_ = std::move(peers); }
  const std::vector<shim::AcousticNode*>& acoustic_nodes() const { return acoustic_nodes_; }
  std::optional<shim::AcousticPeer> acoustic_identity() const;  // the first node's address and transducer now

  // DeviceWorldSource, for the runtimes.
  shim::DeviceWorld world_for(std::optional<DeviceId> device) override;
  shim::TwinOutput& setpoint_output() override { return setpoint_output_; }
  void input_taken(double t_s) override;
  void deadlines_changed() override { deadlines_changed_(); }

  // vehicle_report.cpp: what the vehicle says about itself.
  StatusTotals totals() const;
  std::string link_status(const StatusTotals& totals) const;
  std::string status_text(const StatusTotals& totals, const WorldRunInfo& info) const;  // one status line's part
  nlohmann::ordered_json status_json(const WorldRunInfo& info, double real_elapsed_s) const;
  nlohmann::ordered_json timing_json(const WorldRunInfo& info) const;
  void write_summary(const WorldRunInfo& info, nlohmann::ordered_json world_part);
  void write_timing(const WorldRunInfo& info);

  // vehicle_control.cpp: the control commands about one vehicle.
  nlohmann::ordered_json cmd_devices(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_links(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_faults(const nlohmann::json& arguments);
  // origin: who asked ("control socket", "web view (127.0.0.1:PORT)"): the faults' origin.
  nlohmann::ordered_json cmd_add_fault(const nlohmann::json& arguments, const std::string& origin);
  nlohmann::ordered_json cmd_clear_fault(const nlohmann::json& arguments);
  nlohmann::ordered_json cmd_set_current(const nlohmann::json& value);

 private:
  void build_faults();

  std::string name_;
  BridgeConfig config_;
  sim::WorldSimulation& world_;
  std::size_t index_;
  sim::Vector3 water_current_ned_m_s_;  // the environment's current (config, `ctl set`); a fault's wins while on
  std::function<void()> deadlines_changed_;
  Clock& clock_;
  can::Database dbc_;
  sim::ActuatorSetpoints setpoints_;  // the latest, as the twins commanded them
  SetpointTimeline setpoint_timeline_;
  // The twins' set-point changes: applied at once (the next twin sees them), on the timeline at their times.
  struct SetpointOutput : shim::TwinOutput {
    VehicleRunner& vehicle;
    explicit SetpointOutput(VehicleRunner& v) : vehicle(v) {}
    void set_setpoints(const shim::SetpointChange& change, double t_s) override {
      shim::apply(change, vehicle.setpoints_);
      vehicle.setpoint_timeline_.record(t_s, vehicle.setpoints_);
    }
  };
  SetpointOutput setpoint_output_{*this};
  std::vector<shim::AcousticPeer> peers_;
  std::unique_ptr<RunLogs> logs_;
  std::unique_ptr<EventRateLimiter> device_events_;  // the twins' and links' events, rate-limited
  std::unique_ptr<FaultMarkLog> fault_marks_;
  StepTimingRecorder step_timing_;
  std::unique_ptr<RuntimeContext> context_;
  CanBusRuntime* can_ = nullptr;  // in runtimes_, when CAN twins are wired
  std::vector<std::unique_ptr<BusRuntime>> runtimes_;
  std::vector<shim::AcousticNode*> acoustic_nodes_;  // the twins heard by the other vehicles of a world
  std::unique_ptr<FaultEngine> faults_;
};

}  // namespace lauv::bridge
