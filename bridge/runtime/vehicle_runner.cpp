#include "vehicle_runner.h"

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "config/config_error.h"
#include "faults/scenario_loader.h"
#include "runtime/serial_devices.h"

namespace lauv::bridge {

VehicleRunner::VehicleRunner(std::string name, BridgeConfig config, boost::asio::io_context& io, Clock& clock,
                             sim::WorldSimulation& world, std::size_t index, const std::string& folder,
                             const std::string& pcap_path, std::function<void()> deadlines_changed)
    : name_(std::move(name)),
      config_(std::move(config)),
      world_(world),
      index_(index),
      water_current_ned_m_s_(config_.simulation.environment.current_ned_m_s),
      deadlines_changed_(std::move(deadlines_changed)),
      clock_(clock),
      dbc_(can::Database::load_file(config_.can.dbc_path)),
      setpoint_timeline_(sim::ActuatorSetpoints{}),
      step_timing_(config_.simulation.step_s) {
  setpoints_.fin_angles_rad.assign(config_.simulation.vehicle.tail.fins.size(), 0.0);
  setpoint_timeline_ = SetpointTimeline(setpoints_);
  logs_ = std::make_unique<RunLogs>(folder);
  if (!pcap_path.empty()) logs_->open_pcap(pcap_path);
  device_events_ = std::make_unique<EventRateLimiter>(*logs_);
  logs_->set_wall_clock([this](double t_s) { return clock_.realtime() ? Clock::realtime_now_s() : kFastModeEpoch_s + t_s; });
  for (const auto& warning : dbc_.warnings()) {
    fmt::print(stderr, "lauv-hil: warning: {}{}\n", warning, name_.empty() ? "" : " (vehicle " + name_ + ")");
    logs_->event(0.0, "bridge", "dbc_warning", warning);
  }
  fault_marks_ = std::make_unique<FaultMarkLog>(logs_->folder() + "/faults.log");
  context_ = std::make_unique<RuntimeContext>(RuntimeContext{clock_, *logs_, *device_events_, step_timing_, *this});
  // "both" mixes them: each device's own `enabled` flag then picks its bus.
  if (wires_can(config_.devices_on)) {
    auto can = std::make_unique<CanBusRuntime>(io, config_, dbc_, *context_, *fault_marks_);
    can_ = can.get();
    runtimes_.push_back(std::move(can));
  }
  if (wires_serial(config_.devices_on))
    for (auto& port : make_serial_ports(config_, io, logs_->folder(), *context_)) {
      if (auto* node = port->twin().acoustic_node()) acoustic_nodes_.push_back(node);
      runtimes_.push_back(std::move(port));
    }
  build_faults();
}

VehicleRunner::~VehicleRunner() = default;

void VehicleRunner::build_faults() {
  FaultRunInfo info;
  for (auto& runtime : runtimes_) runtime->describe_devices(info);
  info.serial_buffer_bytes = std::min(BytePacer::kDefaultCapacityBytes, SerialPortRuntime::kReceiveBufferBytes);
  info.fin_count = config_.simulation.vehicle.tail.fins.size();
  faults_ = std::make_unique<FaultEngine>(dbc_, sim::derive_seed(config_.simulation.seed, "faults"), std::move(info), *logs_,
                                          *fault_marks_);
  context_->faults = faults_.get();
}

void VehicleRunner::add_fault(const FaultSpec& fault, const std::string& file) {
  try {
    faults_->add(fault, 0.0);
  } catch (const FaultRefused& e) {
    throw ConfigError(file, fault.origin.line, "", e.detail());
  }
}

void VehicleRunner::add_scenarios(const std::vector<std::string>& files) {
  for (const auto& file : files)
    for (const auto& fault : load_scenario_file(file, dbc_).faults) add_fault(fault, file);
}

shim::DeviceWorld VehicleRunner::world_for(std::optional<DeviceId> device) {
  const sim::VehicleSimulation& simulation = world_.vehicle(index_);
  const sim::VehicleState& truth =
      faults_ && device ? faults_->truth_for(to_string(*device), simulation.state()) : simulation.state();
  return shim::DeviceWorld{truth, simulation.actuators(), setpoints_, config_.simulation.environment, peers_};
}

void VehicleRunner::input_taken(double t_s) { setpoint_timeline_.record(t_s, setpoints_); }

double VehicleRunner::earliest_deadline_s() const {
  double t = kNothingDue_s;
  for (const auto& runtime : runtimes_) t = std::min(t, runtime->next_deadline_s());
  return t;
}

void VehicleRunner::run_due(double t_s) {
  for (auto& runtime : runtimes_)
    if (runtime->next_deadline_s() <= t_s) runtime->run_due(t_s);
}

// Faults: triggers fire or end; reboots happen. Then this vehicle's half of the physics, its
// inputs handed to the step: every command that arrived inside the step acts from its
// arrival time (the set-point timeline), in the water and with the failures of the faults.
void VehicleRunner::begin_step(double t_start, double t_end) {
  sim::VehicleSimulation& simulation = world_.vehicle(index_);
  const PhysicsFaultInputs& physics = faults_->update(t_start, clock_.wall_at_s(t_start), simulation.state(), simulation);
  for (const auto& device : faults_->take_reboots())
    if (const auto id = find_device_id(device))
      for (auto& runtime : runtimes_) runtime->reset_device(*id, t_start);
  for (const auto& [device, code] : faults_->take_error_reply_changes())
    for (auto& runtime : runtimes_)
      if (const auto id = find_device_id(device); id && runtime->set_error_reply(*id, code) == false)
        logs_->event(t_start, device, "fault_error", fmt::format("error code {} is not one this protocol has", code.value_or(0)));
  for (auto& runtime : runtimes_) runtime->begin_step(t_start);
  input_taken(t_start);  // whatever changed the set-points outside a command (a reboot)
  world_.begin_vehicle_step(index_, step_inputs(physics, water_current_ned_m_s_, setpoint_timeline_.at_step_start(),
                                                setpoint_timeline_.changes_before(t_end)));
  setpoint_timeline_.step_done(t_end);
}

void VehicleRunner::end_step(double dt_s) {
  const sim::VehicleSimulation& simulation = world_.vehicle(index_);
  const sim::VehicleState& s = simulation.state();
  for (auto& runtime : runtimes_) runtime->after_step(s.time_s, dt_s);
  input_taken(s.time_s);  // a twin's own timers (a watchdog) may have changed them
  logs_->truth(s.time_s, clock_.wall_at_s(s.time_s), s, simulation.actuators());
}

std::optional<shim::AcousticPeer> VehicleRunner::acoustic_identity() const {
  if (acoustic_nodes_.empty()) return std::nullopt;
  const shim::AcousticNode& node = *acoustic_nodes_.front();
  return shim::AcousticPeer{name_, node.address(), node.transducer_ned_m(world_.vehicle(index_).state())};
}

void VehicleRunner::flush_logs(bool run_over) {
  if (run_over)
    for (auto& runtime : runtimes_) runtime->finish_logs();
  logs_->flush();
  fault_marks_->flush();
  for (auto& runtime : runtimes_) runtime->flush_logs();
}

void VehicleRunner::set_replay(std::shared_ptr<ReplaySchedule> schedule) {
  if (can_ == nullptr)
    throw std::invalid_argument(fmt::format("replay puts frames on the CAN bus, but devices_on is '{}'", to_string(config_.devices_on)));
  logs_->event(0.0, "bridge", "replay",
               fmt::format("{} frames of {} from {} ({}){}", schedule->entries().size(), fmt::join(schedule->nodes(), ","),
                           schedule->source(), schedule->interface(), schedule->loop() ? ", looped" : ""));
  can_->set_replay(std::move(schedule));
}

std::optional<std::string> VehicleRunner::open() {
  for (auto& runtime : runtimes_)
    if (auto error = runtime->open()) return name_.empty() ? *error : fmt::format("vehicle {}: {}", name_, *error);
  return std::nullopt;
}

void VehicleRunner::start(bool quiet, bool realtime) {
  if (can_ != nullptr && !quiet)
    fmt::print(stderr, "lauv-hil: {}{} on {} ({} twins, DBC {}), {} mode, logs in {}\n",
               name_.empty() ? "" : name_ + ": ", config_.simulation.vehicle.name, can_->interface(), can_->twin_count(),
               dbc_.source(), realtime ? "real-time" : "fast", logs_->folder());
  for (auto& runtime : runtimes_) runtime->start(quiet);
  logs_->event(0.0, "bridge", "start", fmt::format("seed {}", config_.simulation.seed));
  if (!quiet)
    fmt::print(stderr, "lauv-hil: {}seed {}{}\n", name_.empty() ? "" : name_ + ": ", config_.simulation.seed,
               faults_->faults().empty() ? "" : fmt::format(", {} faults armed (faults.log marks every frame they touch)", faults_->faults().size()));
  faults_->notify("start", 0.0);
}

void VehicleRunner::power_on(double step_s) {
  if (can_ != nullptr) can_->power_on(step_s);
}

void VehicleRunner::close() {
  for (auto& runtime : runtimes_) runtime->close();
}

}  // namespace lauv::bridge
