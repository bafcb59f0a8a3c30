#include "hil_runner.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/config_error.h"
#include "faults/fault_limits.h"
#include "faults/scenario_loader.h"
#include "lbl_modem_twin.h"
#include "logging/log_text.h"
#include "logging/run_folder.h"
#include "motor_controller_twin.h"
#include "runtime/serial_devices.h"
#include "timing/timing_report.h"  // issue 6 (timing)
#include "sensor_twins.h"
#include "servo_controller_twin.h"

namespace lauv::bridge {

namespace {
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
}

HilRunner::HilRunner(BridgeConfig config, RunOptions options)
    : config_(std::move(config)),
      options_(std::move(options)),
      timer_(io_),
      signals_(io_, SIGINT, SIGTERM, SIGHUP),  // each a clean stop: logs flushed, summary written, exit 0
      dbc_(can::Database::load_file(config_.can.dbc_path)),
      simulation_(config_.simulation.vehicle, config_.simulation.environment, config_.simulation.step_s),
      pacer_(options_.realtime) {
  simulation_.reset(config_.simulation.initial);
  setpoints_.fin_angles_rad.assign(config_.simulation.vehicle.tail.fins.size(), 0.0);
  logs_ = std::make_unique<RunLogs>(create_run_folder(options_.log_dir));
  device_events_ = std::make_unique<EventRateLimiter>(*logs_);
  logs_->set_wall_clock([this](double t_sim_s) { return options_.realtime ? Pacer::realtime_now_s() : kFastModeEpoch_s + t_sim_s; });
  for (const auto& warning : dbc_.warnings()) {
    fmt::print(stderr, "lauv-hil: warning: {}\n", warning);
    logs_->event(0.0, "bridge", "dbc_warning", warning);
  }
  // "both" mixes them: each device's own `enabled` flag then picks its bus.
  if (config_.devices_on == "can" || config_.devices_on == "both") {
    build_twins();
    link_ = std::make_unique<SocketCanLink>(io_, config_.can.interface, receive_filters());
  }
  if (config_.devices_on == "serial" || config_.devices_on == "both") build_serial_ports();
  build_faults();
  const double bitrate_bit_s = dbc_.bitrate_bit_s() > 0 ? dbc_.bitrate_bit_s() : 500000.0;
  max_injected_per_step_ = static_cast<std::size_t>(std::ceil(bitrate_bit_s * config_.simulation.step_s / can_frame_bits(can::CanFrame{})));
  // What the bus can carry in a step (the shortest frames) is what the bridge takes per step.
  if (link_) link_->receive_budget_frames = std::max<std::size_t>(max_injected_per_step_, 16);
}

void HilRunner::build_faults() {
  FaultRunInfo info;
  if (link_) info.can_interface = link_->interface();
  for (const auto& t : twins_) {
    info.can_devices.push_back(t->name());
    info.can_nodes.push_back(t->node());
  }
  for (const auto& p : serial_ports_) {
    info.serial_devices.push_back(p->twin().name());
    // Asking is harmless: normal replies are restored at once.
    if (p->twin().set_error_reply(std::nullopt)) info.error_reply_devices.push_back(p->twin().name());
    info.serial_baud[p->twin().name()] = p->configured_baud();
  }
  info.serial_buffer_bytes = std::min(BytePacer::kDefaultCapacityBytes, SerialPortRuntime::kReceiveBufferBytes);
  if (dbc_.bitrate_bit_s() > 0) info.can_bitrate_bit_s = dbc_.bitrate_bit_s();
  info.fin_count = config_.simulation.vehicle.tail.fins.size();
  fault_marks_ = std::make_unique<FaultMarkLog>(logs_->folder() + "/faults.log");
  faults_ = std::make_unique<FaultEngine>(dbc_, sim::derive_seed(config_.simulation.seed, "faults"), std::move(info), *logs_,
                                          *fault_marks_);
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
  for (auto& port : serial_ports_) {
    port->set_faults(faults_.get());
    port->set_wall_clock([this] { return wall_now_s(); });
  }
}

double HilRunner::wall_now_s() const {
  return options_.realtime ? Pacer::realtime_now_s() : kFastModeEpoch_s + simulation_.state().time_s;
}

void HilRunner::build_serial_ports() {
  serial_ports_ = make_serial_ports(config_, io_, logs_->folder(), *device_events_);
}

HilRunner::~HilRunner() = default;

shim::DeviceWorld HilRunner::world() {
  return shim::DeviceWorld{simulation_.state(), simulation_.actuators(), setpoints_, config_.simulation.environment};
}

void HilRunner::build_twins() {
  const auto& c = config_.can;
  const auto& s = config_.simulation;
  const std::uint64_t seed = s.seed;
  shim::EventSink* events = device_events_.get();
  if (c.motor_controller.common.enabled)
    twins_.push_back(std::make_unique<shim::MotorControllerTwin>(dbc_, c.motor_controller, sim::derive_seed(seed, "mcu"), events));
  if (c.servo_controller.common.enabled)
    twins_.push_back(std::make_unique<shim::ServoControllerTwin>(dbc_, c.servo_controller, s.vehicle.tail.fins.size(),
                                                                 sim::derive_seed(seed, "scu"), events));
  if (c.ahrs.common.enabled)
    twins_.push_back(std::make_unique<shim::AhrsTwin>(dbc_, c.ahrs, s.sensors.ahrs, s.environment, sim::derive_seed(seed, "ahrs"), events));
  if (c.depth_sensor.common.enabled)
    twins_.push_back(std::make_unique<shim::DepthSensorTwin>(dbc_, c.depth_sensor, s.sensors.depth, s.environment,
                                                             sim::derive_seed(seed, "depth"), events));
  if (c.lbl_modem.common.enabled)
    twins_.push_back(std::make_unique<shim::LblModemTwin>(dbc_, c.lbl_modem, sim::derive_seed(seed, "lbl"), events));
  if (c.gps.common.enabled)
    twins_.push_back(std::make_unique<shim::GpsTwin>(dbc_, c.gps, s.sensors.gps, s.environment, sim::derive_seed(seed, "gps"), events));
  for (auto& twin : twins_)
    for (std::uint32_t id : twin->subscribed_ids()) routes_[id].push_back(twin.get());

  // The on-board computer's block of 16 IDs, from the IDs it transmits in the DBC.
  bool any = false;
  for (const auto& m : dbc_.messages()) {
    if (m.transmitter != "OBC" || m.extended) continue;
    obc_block_first_ = any ? std::min(obc_block_first_, m.id & ~0xFu) : (m.id & ~0xFu);
    obc_block_last_ = any ? std::max(obc_block_last_, m.id | 0xFu) : (m.id | 0xFu);
    any = true;
  }
}

std::vector<can_filter> HilRunner::receive_filters() const {
  // Only the on-board computer's block reaches us: a flood of unrelated IDs is dropped by
  // the kernel and cannot crowd out the commands.
  std::vector<can_filter> filters;
  for (std::uint32_t base = obc_block_first_; base <= obc_block_last_; base += 16) filters.push_back({base, CAN_SFF_MASK & ~0xFu});
  return filters;
}

void HilRunner::send(const can::CanFrame& frame, double t_send_s) { queue_egress({t_send_s, sequence_++, frame}); }

void HilRunner::queue_egress(TimedFrame f) {
  if (egress_.size() >= kMaxQueuedFrames) {
    ++bus_.tx_queue_overflow;
    return;
  }
  egress_.push(std::move(f));
}

void HilRunner::on_frame(const ReceivedCanFrame& rx) {
  ++bus_.rx_frames;
  ReceivedCanFrame stamped = rx;
  if (!options_.realtime) stamped.wall_time_s = wall_now_s();  // fast mode: virtual stamps, reproducible logs
  // Staged here and handed to the log writer at the end of each receive batch (on_batch).
  logs_->can_frame(stamped.wall_time_s, link_->interface(), rx.frame, true);
  ingress_.push_back(stamped);
}

void HilRunner::route_command(const can::CanFrame& frame, double t_now, double wall_rx_s, shim::DeviceWorld& w) {
  if (options_.realtime) step_timing_.record_command(step_wall_s_ - wall_rx_s);  // one clock read a step
  const auto route = routes_.find(frame.id);
  if (!frame.extended && route != routes_.end()) {
    for (auto* twin : route->second) twin->receive(frame, t_now, w);
    if (!first_command_seen_) {
      first_command_seen_ = true;
      faults_->notify("first_command", t_now);
    }
  } else if (dbc_.find_message(frame.id, frame.extended) != nullptr) {
    ++bus_.not_for_a_twin;
  } else {
    ++bus_.unknown_from_obc;
    device_events_->event(t_now, "bus", "bad_frame", fmt::format("unknown ID 0x{:03X} from the OBC's block", frame.id));
  }
}

void HilRunner::step() {
  const double t_now = simulation_.state().time_s;
  const double wall_now = wall_now_s();
  step_wall_s_ = wall_now;
  // 0. Faults: triggers fire or end; physics faults reach the simulation; reboots happen.
  faults_->update(t_now, wall_now, simulation_.state(), simulation_);
  for (const auto& device : faults_->take_reboots()) {
    for (auto& twin : twins_)
      if (twin->name() == device) twin->reset(t_now);
    for (auto& port : serial_ports_)
      if (port->twin().name() == device) port->twin().reset(t_now);
  }
  for (const auto& [device, code] : faults_->take_error_reply_changes())
    for (auto& port : serial_ports_)
      if (port->twin().name() == device && !port->twin().set_error_reply(code))
        logs_->event(t_now, device, "fault_error", fmt::format("error code {} is not one this protocol has", code.value_or(0)));
  // 1. Commands received since the last step (or held by a delay fault until now) take effect;
  // the link takes at most its receive budget per step (a flood waits in the kernel's queue).
  if (link_) link_->begin_step();
  shim::DeviceWorld w = world();
  while (!delayed_ingress_.empty() && delayed_ingress_.top().t_s <= t_now + 1e-9) {
    const TimedFrame f = delayed_ingress_.top();
    delayed_ingress_.pop();
    route_command(f.frame, t_now, f.wall_rx_s, w);
  }
  while (!ingress_.empty()) {
    const ReceivedCanFrame rx = ingress_.front();
    ingress_.pop_front();
    faulted_scratch_.clear();
    faults_->can_in(rx.frame, t_now, wall_now, faulted_scratch_);
    for (const auto& f : faulted_scratch_) {
      if (f.t_s <= t_now + 1e-12) {
        route_command(f.frame, t_now, rx.wall_time_s, w);
      } else {
        TimedFrame held{f.t_s, sequence_++, f.frame};
        held.wall_rx_s = rx.wall_time_s;
        delayed_ingress_.push(held);
      }
    }
  }
  for (auto& port : serial_ports_) {
    shim::DeviceWorld pw{faults_->truth_for(port->twin().name(), simulation_.state()), simulation_.actuators(), setpoints_,
                         config_.simulation.environment};
    port->before_step(t_now, pw);
    if (!first_serial_request_seen_ && port->twin().counters().requests > 0) {
      first_serial_request_seen_ = true;
      faults_->notify("first_serial_request", t_now);
    }
  }
  // 2-3. Actuators and physics. A diverged state stops the run (exit status 4), logs and
  // summary written, instead of reaching ODE.
  const sim::VehicleState* stepped = nullptr;
  try {
    stepped = &simulation_.step(setpoints_);
  } catch (const sim::DivergedError& e) {
    fmt::print(stderr, "lauv-hil: {}\n", e.what());
    logs_->event(t_now, "bridge", "diverged", e.what());
    exit_code_ = 4;
    stop("diverged");
    return;
  }
  const sim::VehicleState& s = *stepped;
  ++steps_done_;
  // 4. The twins sample the new truth (as each of them sees it) and queue the frames due
  // before the next step; faults inject theirs.
  const double dt = config_.simulation.step_s;
  for (auto& twin : twins_) {
    shim::DeviceWorld tw{faults_->truth_for(twin->name(), s), simulation_.actuators(), setpoints_, config_.simulation.environment};
    twin->advance(s.time_s, dt, tw, *this);
  }
  for (auto& port : serial_ports_) {
    shim::DeviceWorld pw{faults_->truth_for(port->twin().name(), s), simulation_.actuators(), setpoints_,
                         config_.simulation.environment};
    port->after_step(s.time_s, dt, pw);
  }
  if (link_) {
    faulted_scratch_.clear();
    faults_->can_injections(s.time_s, s.time_s + dt, faulted_scratch_);
    // Injected frames beyond what the bus carries in a step (several floods at once) are
    // clamped here and counted: each fault alone was checked against the bus when added.
    std::size_t injected_this_step = 0;
    for (const auto& f : faulted_scratch_) {
      if (++injected_this_step > max_injected_per_step_) {
        ++bus_.injections_clamped;
        continue;
      }
      TimedFrame injected{f.t_s, sequence_++, f.frame, true};
      injected.fault_id = f.fault_id;
      injected.fault_action = f.action;
      queue_egress(injected);
    }
  }
  sim_time_s_ = s.time_s;
  // 5. Truth with both clocks.
  logs_->truth(s.time_s, wall_now_s(), s, simulation_.actuators());
}

void HilRunner::send_due(double t_limit_s) {
  if (!serial_ports_.empty()) {
    const double wall_s = wall_now_s();
    for (auto& port : serial_ports_) {
      // issue 6 (timing): in real time t_limit_s is the wall's virtual time now; fast mode
      // writes every byte at its nominal departure.
      if (const double due_s = port->next_departure_s(); due_s <= t_limit_s)
        step_timing_.record_serial_send(options_.realtime ? t_limit_s - due_s : 0.0);
      port->send_due(t_limit_s, wall_s);
    }
  }
  const double send_wall_s = options_.realtime ? Pacer::realtime_now_s() : 0.0;
  // At most twice what the bus carries in a step per call: a backlog goes out over the next
  // wakes (due at once), with the loop's other work in between.
  const std::size_t max_frames = 2 * std::max<std::size_t>(max_injected_per_step_, 32);
  while (!egress_.empty() && egress_.top().t_s <= t_limit_s && outgoing_.size() < max_frames) {
    const TimedFrame f = egress_.top();
    egress_.pop();
    if (f.faults_applied) {
      transmit(f);
      continue;
    }
    // Faults act when the frame would leave the device: dropped, held, copied or altered here.
    faulted_scratch_.clear();
    faults_->can_out(f.frame, f.t_s, options_.realtime ? send_wall_s : kFastModeEpoch_s + f.t_s, faulted_scratch_);
    for (const auto& o : faulted_scratch_) {
      TimedFrame g{o.t_s, sequence_++, o.frame, true};
      g.fault_id = o.fault_id;
      g.fault_action = o.action;
      if (o.t_s <= f.t_s) {
        transmit(g);
      } else {
        queue_egress(g);
      }
    }
  }
  flush_outgoing();
}

void HilRunner::transmit(const TimedFrame& f) { outgoing_.push_back(f); }

void HilRunner::flush_outgoing() {
  if (outgoing_.empty() || !link_) return;
  // One clock read and one sendmmsg() per batch, not per frame: a flood costs the bus's
  // frames, not a system call each.
  const double stamp_s = options_.realtime ? Pacer::realtime_now_s() : 0.0;
  const double elapsed_s = options_.realtime ? pacer_.wall_elapsed_s() : 0.0;
  outgoing_frames_.clear();
  for (const auto& f : outgoing_) outgoing_frames_.push_back(f.frame);
  link_->send_many(outgoing_frames_, outgoing_sent_);
  for (std::size_t i = 0; i < outgoing_.size(); ++i) {
    const TimedFrame& f = outgoing_[i];
    const double frame_stamp_s = options_.realtime ? stamp_s : kFastModeEpoch_s + f.t_s;
    // issue 6 (timing): actual send (wall, as virtual time) against the frame's nominal time.
    step_timing_.record_frame_send(options_.realtime ? elapsed_s - f.t_s : 0.0);
    if (outgoing_sent_[i]) {
      ++bus_.tx_frames;
      logs_->can_frame(frame_stamp_s, link_->interface(), f.frame, false);
    }
    if (f.fault_action != nullptr) {
      const FaultEngine::Entry* e = faults_->find(f.fault_id);
      fault_marks_->can(frame_stamp_s, f.t_s, link_->interface(), f.frame, true, f.fault_action, f.fault_id, e ? e->spec.name : "?");
    }
  }
  outgoing_.clear();
}

void HilRunner::schedule_wake() {
  if (stopping_ || paused_) return;
  const double next_step_t = static_cast<double>(steps_done_) * config_.simulation.step_s;
  double next_t = next_step_t;
  if (!egress_.empty()) next_t = std::min(next_t, egress_.top().t_s);
  for (const auto& port : serial_ports_) next_t = std::min(next_t, port->next_departure_s());
  const auto deadline = std::chrono::steady_clock::time_point(std::chrono::nanoseconds(pacer_.deadline_ns(next_t)));
  timer_.expires_at(deadline);
  timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) wake();
  });
}

void HilRunner::wake() {
  const double dt = config_.simulation.step_s;
  // The accumulator: run every step whose deadline has passed (catch-up after a late wake).
  // issue 6 (timing): one clock read when a step starts (its lateness), one when it is done.
  step_timing_.begin_wake();
  // A catch-up yields to the other handlers (signals, links, control) every kMaxStepsPerWake
  // steps or kMaxWakeWork_s of work: the next wake is due at once and goes on.
  const std::int64_t wake_start_ns = Pacer::monotonic_now_ns();
  int steps_this_wake = 0;
  while (!stopping_ && !paused_ && steps_this_wake < kMaxStepsPerWake &&
         Pacer::monotonic_now_ns() - wake_start_ns < static_cast<std::int64_t>(kMaxWakeWork_s * 1e9)) {
    ++steps_this_wake;
    const std::int64_t deadline_ns = pacer_.deadline_ns(static_cast<double>(steps_done_) * dt);
    const std::int64_t start_ns = Pacer::monotonic_now_ns();
    if (start_ns < deadline_ns) break;
    max_lateness_s_ = std::max(max_lateness_s_, static_cast<double>(start_ns - deadline_ns) * 1e-9);
    // (No io_.poll() here: Asio forbids polling from inside run(). Frames arriving during a
    // catch-up are taken by their handler right after and apply at the next step.)
    step();
    step_timing_.record_step(deadline_ns, start_ns, Pacer::monotonic_now_ns());
    if (options_.duration_s > 0.0 && simulation_.state().time_s >= options_.duration_s - 1e-9) stop("duration reached");
  }
  step_timing_.end_wake();
  send_due(pacer_.wall_elapsed_s());
  logs_->flush();
  fault_marks_->flush();
  for (auto& port : serial_ports_) port->flush();
  report_log_write_failures();
  if (Pacer::realtime_now_s() >= next_status_wall_s_) {
    print_status(false);
    next_status_wall_s_ = Pacer::realtime_now_s() + options_.status_period_s;
  }
  schedule_wake();
}

std::string HilRunner::link_status() const {
  if (link_) return link_->up() ? "can up" : "can DOWN";
  std::uint64_t in = 0, out = 0;
  for (const auto& p : serial_ports_) {
    in += p->link().counters().bytes_in;
    out += p->link().counters().bytes_out;
  }
  return fmt::format("serial {} B in {} B out", in, out);
}

void HilRunner::print_status(bool final_line) {
  if (options_.quiet && !final_line) return;
  const auto& s = simulation_.state();
  std::uint64_t bad = bus_.unknown_from_obc;
  for (const auto& t : twins_) bad += t->counters().bad_frames();
  const double wall = pacer_.wall_elapsed_s();
  const std::string line = fmt::format(
      "t {:7.2f} s  rtf {:5.2f}  depth {:6.2f} m  speed {:4.2f} m/s  heading {:6.1f} deg  pitch {:6.1f} deg  "
      "rx {} tx {}  bad {}  link {}  late p99 {:.2f} ms  overruns {}{}",
      s.time_s, wall > 0 ? s.time_s / wall : 0.0, s.depth_m(), s.nu(0), s.euler.psi_rad * kDegPerRad,
      s.euler.theta_rad * kDegPerRad, bus_.rx_frames, bus_.tx_frames, bad, link_status(),
      step_timing_.step_lateness().quantile_s(0.99) * 1e3, step_timing_.overruns(),  // issue 6 (timing)
      log_write_failures().empty() ? std::string() : fmt::format("  LOG WRITE ERRORS {}", log_write_failures().size()));
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  if (tty && !final_line) {
    fmt::print(stderr, "\r{}\033[K", line);
  } else {
    fmt::print(stderr, "{}{}\n", tty ? "\r" : "", line);
  }
  std::fflush(stderr);
}

void HilRunner::write_summary() {
  nlohmann::ordered_json j;
  const auto& s = simulation_.state();
  j["t_sim_s"] = s.time_s;
  j["steps"] = steps_done_;
  j["max_step_lateness_s"] = max_lateness_s_;
  // issue 6 (timing): every metric's statistics (timing.json has the buckets too).
  j["timing"] = nlohmann::ordered_json::object();
  for (const auto& [name, h] : step_timing_.metrics()) j["timing"][name] = StepTimingRecorder::stats_json(*h);
  j["timing_counters"] = step_timing_.counters_json();
  nlohmann::ordered_json faults = nlohmann::ordered_json::array();
  for (const auto& e : faults_->faults())
    faults.push_back({{"id", e.id}, {"name", log_text(e.spec.name)}, {"kind", to_string(e.spec.kind)}, {"state", to_string(e.state)},
                      {"activations", e.activations}, {"frames_touched", e.frames_touched}});
  j["faults"] = faults;
  j["fault_marks"] = fault_marks_->lines();
  j["events_suppressed"] = device_events_->suppressed();  // beyond the rate limit (EventRateLimiter)
  if (link_) {
    j["bus"] = {{"interface", link_->interface()},
                {"rx_frames", bus_.rx_frames},
                {"tx_frames", bus_.tx_frames},
                {"tx_dropped", link_->counters().tx_dropped},
                {"unknown_from_obc", bus_.unknown_from_obc},
                {"not_for_a_twin", bus_.not_for_a_twin},
                {"link_losses", link_->counters().link_losses},
                {"reopens", link_->counters().reopens},
                {"rx_errors", link_->counters().rx_errors},
                {"rx_kernel_overflow", link_->counters().rx_kernel_overflow},
                {"rx_budget_deferrals", link_->counters().rx_budget_deferrals},
                {"tx_queue_overflow", bus_.tx_queue_overflow},
                {"injections_clamped", bus_.injections_clamped}};
  }
  for (const auto& p : serial_ports_) {
    const auto& tc = p->twin().counters();
    const auto& lc = p->link().counters();
    j["serial"][p->twin().name()] = {{"link", p->link().describe()},      {"bytes_in", lc.bytes_in},
                                     {"bytes_out", lc.bytes_out},         {"bytes_dropped", lc.bytes_dropped},
                                     {"requests", tc.requests},           {"bad_requests", tc.bad_requests},
                                     {"discarded_bytes", tc.discarded_bytes}};
    const SerialPortCounters pc = p->counters();
    auto& sj = j["serial"][p->twin().name()];
    sj["rx_overrun_bytes"] = pc.rx_overrun_bytes;
    sj["rx_deferred_steps"] = pc.rx_deferred_steps;
    sj["rx_buffer_max_bytes"] = pc.rx_buffer_max_bytes;
    sj["tx_overflow_bytes"] = pc.tx_overflow_bytes;
    sj["tx_overflow_blocks"] = pc.tx_overflow_blocks;
    sj["tx_queue_max_bytes"] = pc.tx_queue_max_bytes;
    sj["delayed_dropped_bytes"] = pc.delayed_dropped_bytes;
  }
  for (const auto& t : twins_) {
    const auto& c = t->counters();
    j["devices"][t->name()] = {{"state", static_cast<int>(t->state())},  {"frames_in", c.frames_in},
                               {"frames_out", c.frames_out},             {"wrong_length", c.wrong_length},
                               {"bad_crc", c.bad_crc},                   {"stale", c.stale},
                               {"ignored_while_booting", c.ignored_while_booting}, {"lost_commands", c.lost_commands}};
  }
  // Written last: every failure before it is in here (its own, if any, goes to stderr).
  nlohmann::ordered_json write_errors = nlohmann::ordered_json::array();
  for (const auto& f : log_write_failures()) write_errors.push_back(log_text(f.message));
  j["log_write_errors"] = write_errors;
  // issue 10: lines the log writer's full queue dropped, per file; can.log lines too late for its window.
  j["log_lines_dropped"] = nlohmann::ordered_json::object();
  for (const auto& d : log_lines_dropped()) j["log_lines_dropped"][log_text(d.path)] = d.lines;
  j["can_log_out_of_order"] = logs_->can_file().lines_out_of_order();
  try {
    write_whole_file(logs_->folder() + "/summary.json", json_text(j, 2) + "\n");
  } catch (const std::exception&) {
    report_log_write_failures();
  }
}

// New log write failures since the last call: on stderr (naming the file), as an event, and
// the run ends with exit status 1. The status line and summary.json count them.
void HilRunner::report_log_write_failures() {
  const auto& failures = log_write_failures();
  for (; reported_write_failures_ < failures.size(); ++reported_write_failures_) {
    const std::string& message = failures[reported_write_failures_].message;
    fmt::print(stderr, "{}lauv-hil: error: {}\n", ::isatty(STDERR_FILENO) != 0 ? "\r\033[K" : "", log_text(message));
    logs_->event(simulation_.state().time_s, "bridge", "log_write_error", message);
  }
  // issue 10: lines dropped because the log writer's queue was full (counted in summary.json).
  const auto dropped = log_lines_dropped();
  for (; reported_dropping_logs_ < dropped.size(); ++reported_dropping_logs_) {
    const std::string message = fmt::format("{}: the log writer's queue is full ({} bytes), lines dropped (counted in summary.json)",
                                            dropped[reported_dropping_logs_].path, default_log_writer().queue_cap_bytes());
    fmt::print(stderr, "{}lauv-hil: warning: {}\n", ::isatty(STDERR_FILENO) != 0 ? "\r\033[K" : "", log_text(message));
    logs_->event(simulation_.state().time_s, "bridge", "log_lines_dropped", message);
  }
}

// issue 6 (timing): timing.json / timing.csv in the run folder (read by `lauv-hil jitter`).
void HilRunner::write_timing() {
  nlohmann::ordered_json counters = step_timing_.counters_json();
  counters["mode"] = options_.realtime ? "realtime" : "fast";
  counters["t_sim_s"] = simulation_.state().time_s;
  counters["max_step_lateness_s"] = max_lateness_s_;
  counters["realtime_applied"] = rt_outcome_.applied;
  counters["realtime_warnings"] = rt_outcome_.warnings;
  try {
    write_timing_files(logs_->folder(), step_timing_.metrics(), counters);
  } catch (const std::exception& e) {
    // A write failure is reported with the others (and fails the run); anything else here.
    if (log_write_failures().empty()) fmt::print(stderr, "lauv-hil: no timing files: {}\n", e.what());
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
  if (link_) {
    if (const auto error = link_->open()) {
      fmt::print(stderr, "lauv-hil: {}\n", *error);
      return 5;
    }
    if (!options_.quiet)
      fmt::print(stderr, "lauv-hil: {} on {} ({} twins, DBC {}), {} mode, logs in {}\n", config_.simulation.vehicle.name,
                 link_->interface(), twins_.size(), dbc_.source(), options_.realtime ? "real-time" : "fast", logs_->folder());
    link_->start([this](const ReceivedCanFrame& rx) { on_frame(rx); },
                 [this](bool up, const std::string& why) {
                   logs_->event(simulation_.state().time_s, "bus", up ? "link_up" : "link_down", why);
                 },
                 [this] { logs_->flush(); });
  }
  for (auto& port : serial_ports_) {
    if (const auto error = port->open()) {
      fmt::print(stderr, "lauv-hil: {}: {}\n", port->twin().name(), *error);
      return 5;
    }
    port->start(&sim_time_s_);
    if (!options_.quiet) fmt::print(stderr, "lauv-hil: {} on {}\n", port->twin().name(), port->link().describe());
  }
  open_control();
  signals_.async_wait([this](const boost::system::error_code& ec, int signal_number) {
    if (!ec) stop(fmt::format("signal {}", signal_number));
  });
  logs_->event(0.0, "bridge", "start", fmt::format("seed {}", config_.simulation.seed));
  if (!options_.quiet || !faults_->faults().empty())
    fmt::print(stderr, "lauv-hil: seed {}{}\n", config_.simulation.seed,
               faults_->faults().empty() ? "" : fmt::format(", {} faults armed (faults.log marks every frame they touch)", faults_->faults().size()));
  faults_->notify("start", 0.0);
  // issue 6 (timing): --rt (SCHED_FIFO, mlockall) and --cpu, each refusal a clear warning.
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
  pacer_.start();
  // The twins' first frames (heartbeats at power-on) before the first step.
  shim::DeviceWorld w = world();
  for (auto& twin : twins_) twin->advance(0.0, config_.simulation.step_s, w, *this);

  if (options_.realtime) {
    schedule_wake();
    io_.run();
  } else {
    while (!stopping_) {
      io_.poll();
      if (paused_) {
        io_.run_one_for(std::chrono::milliseconds(100));  // only the control socket and signals
        io_.restart();
        continue;
      }
      const std::int64_t compute_start_ns = Pacer::monotonic_now_ns();  // issue 6 (timing)
      step();
      step_timing_.record_unpaced_step(Pacer::monotonic_now_ns() - compute_start_ns);
      send_due(simulation_.state().time_s + config_.simulation.step_s);
      if (options_.duration_s > 0.0 && simulation_.state().time_s >= options_.duration_s - 1e-9) stop("duration reached");
      if (steps_done_ % 100 == 0) {
        logs_->flush();
        fault_marks_->flush();
        for (auto& port : serial_ports_) port->flush();
        report_log_write_failures();
        if (Pacer::realtime_now_s() >= next_status_wall_s_) {
          print_status(false);
          next_status_wall_s_ = Pacer::realtime_now_s() + options_.status_period_s;
        }
      }
    }
  }
  logs_->flush();
  fault_marks_->flush();
  for (auto& port : serial_ports_) port->flush();
  write_timing();  // issue 6 (timing)
  logs_->sync();   // the events above; everything handed to the log writer is written
  report_log_write_failures();
  write_summary();
  print_status(true);
  if (link_) link_->close();
  if (control_) control_->close();
  if (!log_write_failures().empty() && exit_code_ == 0) return 1;  // the logs are not whole
  return exit_code_;
}

}  // namespace lauv::bridge
