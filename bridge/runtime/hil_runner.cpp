#include "hil_runner.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>

#include <fmt/format.h>

#include "config/config_error.h"
#include "faults/scenario_loader.h"
#include "logging/run_folder.h"
#include "runtime/serial_devices.h"

namespace lauv::bridge {

HilRunner::HilRunner(BridgeConfig config, RunOptions options)
    : config_(std::move(config)),
      options_(std::move(options)),
      clock_(options_.realtime, options_.speedup),
      timer_(io_, clock_, [this] { wake(); }),
      signals_(io_, SIGINT, SIGTERM, SIGHUP),  // each a clean stop: logs flushed, summary written, exit 0
      dbc_(can::Database::load_file(config_.can.dbc_path)),
      simulation_(config_.simulation.vehicle, config_.simulation.environment, config_.simulation.step_s),
      setpoint_timeline_(sim::ActuatorSetpoints{}) {
  check_command_table();
  simulation_.reset(config_.simulation.initial);
  setpoints_.fin_angles_rad.assign(config_.simulation.vehicle.tail.fins.size(), 0.0);
  setpoint_timeline_ = SetpointTimeline(setpoints_);
  logs_ = std::make_unique<RunLogs>(create_run_folder(options_.log_dir));
  if (!options_.pcap_path.empty()) logs_->open_pcap(options_.pcap_path);
  device_events_ = std::make_unique<EventRateLimiter>(*logs_);
  logs_->set_wall_clock([this](double t_s) { return clock_.realtime() ? Clock::realtime_now_s() : kFastModeEpoch_s + t_s; });
  for (const auto& warning : dbc_.warnings()) {
    fmt::print(stderr, "lauv-hil: warning: {}\n", warning);
    logs_->event(0.0, "bridge", "dbc_warning", warning);
  }
  fault_marks_ = std::make_unique<FaultMarkLog>(logs_->folder() + "/faults.log");
  context_ = std::make_unique<RuntimeContext>(RuntimeContext{clock_, *logs_, *device_events_, step_timing_, *this});
  // "both" mixes them: each device's own `enabled` flag then picks its bus.
  if (config_.devices_on == "can" || config_.devices_on == "both") {
    auto can = std::make_unique<CanBusRuntime>(io_, config_, dbc_, *context_, *fault_marks_);
    can_ = can.get();
    runtimes_.push_back(std::move(can));
  }
  if (config_.devices_on == "serial" || config_.devices_on == "both")
    for (auto& port : make_serial_ports(config_, io_, logs_->folder(), *context_)) runtimes_.push_back(std::move(port));
  build_faults();
}

HilRunner::~HilRunner() = default;

void HilRunner::build_faults() {
  FaultRunInfo info;
  for (auto& runtime : runtimes_) runtime->describe_devices(info);
  info.serial_buffer_bytes = std::min(BytePacer::kDefaultCapacityBytes, SerialPortRuntime::kReceiveBufferBytes);
  info.fin_count = config_.simulation.vehicle.tail.fins.size();
  faults_ = std::make_unique<FaultEngine>(dbc_, sim::derive_seed(config_.simulation.seed, "faults"), std::move(info), *logs_,
                                          *fault_marks_);
  context_->faults = faults_.get();
  for (const auto& file : options_.scenario_files) {
    const Scenario scenario = load_scenario_file(file, dbc_);
    for (const auto& fault : scenario.faults) {
      try {
        faults_->add(fault, 0.0);
      } catch (const std::invalid_argument& e) {
        const auto colon = fault.origin.rfind(':');
        throw ConfigError(file, std::atoi(fault.origin.c_str() + colon + 1), "", std::string(e.what()).substr(fault.origin.size() + 2));
      }
    }
  }
}

shim::DeviceWorld HilRunner::world_for(const std::string& device) {
  const sim::VehicleState& truth = faults_ && !device.empty() ? faults_->truth_for(device, simulation_.state()) : simulation_.state();
  return shim::DeviceWorld{truth, simulation_.actuators(), setpoints_, config_.simulation.environment};
}

void HilRunner::input_taken(double t_s) { setpoint_timeline_.record(t_s, setpoints_); }

void HilRunner::deadlines_changed() {
  if (running_ && clock_.realtime() && !stopping_ && !paused_) timer_.arm(earliest_deadline_s());
}

double HilRunner::earliest_deadline_s() const {
  double t = next_step_end_s();
  for (const auto& runtime : runtimes_) t = std::min(t, runtime->next_deadline_s());
  return t;
}

// One physics step, [t_k, t_k+1), computed when its end is due: every command that arrived
// inside it acts from its arrival time (the set-point timeline); then the twins sample the
// new truth and queue what they send until the next step.
void HilRunner::step() {
  const double t_start = simulation_.state().time_s;
  const double dt = config_.simulation.step_s;
  const double t_end = next_step_end_s();
  clock_.resync();
  // Faults: triggers fire or end; physics faults reach the simulation; reboots happen.
  faults_->update(t_start, clock_.wall_at_s(t_start), simulation_.state(), simulation_);
  for (const auto& device : faults_->take_reboots())
    for (auto& runtime : runtimes_) runtime->reset_device(device, t_start);
  for (const auto& [device, code] : faults_->take_error_reply_changes())
    for (auto& runtime : runtimes_)
      if (runtime->set_error_reply(device, code) == false)
        logs_->event(t_start, device, "fault_error", fmt::format("error code {} is not one this protocol has", code.value_or(0)));
  for (auto& runtime : runtimes_) runtime->begin_step(t_start);
  input_taken(t_start);  // whatever changed the set-points outside a command (a reboot)
  // A diverged state stops the run (exit status 4), logs and summary written, before ODE.
  const sim::VehicleState* stepped = nullptr;
  try {
    stepped = &simulation_.step(setpoint_timeline_.at_step_start(), setpoint_timeline_.changes_before(t_end));
  } catch (const sim::DivergedError& e) {
    fmt::print(stderr, "lauv-hil: {}\n", e.what());
    logs_->event(t_start, "bridge", "diverged", e.what());
    exit_code_ = 4;
    stop("diverged");
    return;
  }
  setpoint_timeline_.step_done(t_end);
  const sim::VehicleState& s = *stepped;
  ++steps_done_;
  for (auto& runtime : runtimes_) runtime->after_step(s.time_s, dt);
  input_taken(s.time_s);  // a twin's own timers (a watchdog) may have changed them
  logs_->truth(s.time_s, clock_.wall_at_s(s.time_s), s, simulation_.actuators());
  if (options_.duration_s > 0.0 && s.time_s >= options_.duration_s - 1e-9) stop("duration reached");
}

void HilRunner::run_due(double t_s) {
  for (auto& runtime : runtimes_)
    if (runtime->next_deadline_s() <= t_s) runtime->run_due(t_s);
}

// Real time: the timer fired at the earliest deadline. Every step whose end has passed runs
// (catch-up after a late wake, bounded), then everything else due.
void HilRunner::wake() {
  if (stopping_ || paused_) return;
  step_timing_.begin_wake();
  const std::int64_t wake_start_ns = Clock::monotonic_now_ns();
  int steps_this_wake = 0;
  while (!stopping_ && !paused_ && steps_this_wake < kMaxStepsPerWake &&
         Clock::monotonic_now_ns() - wake_start_ns < static_cast<std::int64_t>(kMaxWakeWork_s * 1e9)) {
    const std::int64_t deadline_ns = clock_.deadline_ns(next_step_end_s());
    const std::int64_t start_ns = Clock::monotonic_now_ns();
    if (start_ns < deadline_ns) break;
    ++steps_this_wake;
    max_lateness_s_ = std::max(max_lateness_s_, static_cast<double>(start_ns - deadline_ns) * 1e-9);
    // (No io_.poll() here: Asio forbids polling from inside run(); input arriving during a
    // catch-up is taken by its handler right after, at its arrival time.)
    step();
    step_timing_.record_step(deadline_ns, start_ns, Clock::monotonic_now_ns());
  }
  step_timing_.end_wake();
  run_due(clock_.now_s());
  housekeeping();
  if (!stopping_ && !paused_) timer_.arm(earliest_deadline_s());
}

// Fast mode: the same steps and runtimes, popped without waiting. Output due before the next
// step goes out right after a step, stamped with its nominal virtual time; input from
// outside (control socket, a process on the links) is polled once a step.
void HilRunner::run_fast() {
  while (!stopping_) {
    io_.poll();
    if (paused_) {
      io_.run_one_for(std::chrono::milliseconds(100));  // only the control socket and signals
      io_.restart();
      continue;
    }
    const std::int64_t compute_start_ns = Clock::monotonic_now_ns();
    clock_.advance_to(next_step_end_s());
    step();
    step_timing_.record_unpaced_step(Clock::monotonic_now_ns() - compute_start_ns);
    // Everything due before the next step, at its nominal time (the logs' stamps).
    run_due(simulation_.state().time_s + config_.simulation.step_s);
    if (steps_done_ % 100 == 0) housekeeping();
  }
}

void HilRunner::flush_logs() {
  logs_->flush();
  fault_marks_->flush();
  for (auto& runtime : runtimes_) runtime->flush_logs();
}

void HilRunner::housekeeping() {
  flush_logs();
  report_log_write_failures();
  if (Clock::realtime_now_s() >= next_status_wall_s_) {
    print_status(false);
    next_status_wall_s_ = Clock::realtime_now_s() + options_.status_period_s;
  }
}

void HilRunner::stop(const std::string& why) {
  if (stopping_) return;
  stopping_ = true;
  logs_->event(simulation_.state().time_s, "bridge", "stop", why);
  timer_.cancel();
  signals_.cancel();
  io_.stop();
}

int HilRunner::run() {
  for (auto& runtime : runtimes_) {
    if (const auto error = runtime->open()) {
      fmt::print(stderr, "lauv-hil: {}\n", *error);
      return 5;
    }
  }
  if (can_ != nullptr && !options_.quiet)
    fmt::print(stderr, "lauv-hil: {} on {} ({} twins, DBC {}), {} mode, logs in {}\n", config_.simulation.vehicle.name,
               can_->interface(), can_->twin_count(), dbc_.source(), options_.realtime ? "real-time" : "fast", logs_->folder());
  for (auto& runtime : runtimes_) runtime->start(options_.quiet);
  open_control();
  signals_.async_wait([this](const boost::system::error_code& ec, int signal_number) {
    if (!ec) stop(fmt::format("signal {}", signal_number));
  });
  logs_->event(0.0, "bridge", "start", fmt::format("seed {}", config_.simulation.seed));
  if (!options_.quiet || !faults_->faults().empty())
    fmt::print(stderr, "lauv-hil: seed {}{}\n", config_.simulation.seed,
               faults_->faults().empty() ? "" : fmt::format(", {} faults armed (faults.log marks every frame they touch)", faults_->faults().size()));
  faults_->notify("start", 0.0);
  // --rt (SCHED_FIFO, mlockall) and --cpu, each refusal a clear warning.
  if (options_.rt.fifo_and_lock || options_.rt.cpu) {
    rt_outcome_ = apply_realtime(options_.rt);
    for (const auto& a : rt_outcome_.applied) {
      fmt::print(stderr, "lauv-hil: real-time: {}\n", a);
      logs_->event(0.0, "bridge", "realtime", a);
    }
    for (const auto& w : rt_outcome_.warnings) {
      fmt::print(stderr, "lauv-hil: warning: {}\n", w);
      logs_->event(0.0, "bridge", "realtime_warning", w);
    }
  }
  clock_.start();
  running_ = true;
  // The twins' first frames (heartbeats at power-on) before the first step.
  if (can_ != nullptr) can_->power_on(config_.simulation.step_s);
  if (options_.realtime) {
    run_due(0.0);
    timer_.arm(earliest_deadline_s());
    io_.run();
  } else {
    run_due(0.0);
    run_fast();
  }
  running_ = false;
  flush_logs();
  write_timing();
  logs_->sync();  // the events above; everything handed to the log writer is written
  report_log_write_failures();
  write_summary();
  print_status(true);
  for (auto& runtime : runtimes_) runtime->close();
  if (control_) control_->close();
  if (!log_write_failures().empty() && exit_code_ == 0) return 1;  // the logs are not whole
  return exit_code_;
}

}  // namespace lauv::bridge
