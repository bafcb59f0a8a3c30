#include "can_bus_runtime.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "devices/device_registry.h"
#include "faults/fault_limits.h"
#include "logging/fault_mark_log.h"
#include "logging/run_logs.h"
#include "time/clock.h"
#include "timing/step_timing_recorder.h"
#include "transport/can_interface_info.h"

namespace lauv::bridge {

CanBusRuntime::CanBusRuntime(boost::asio::io_context& io, const BridgeConfig& config, const can::Database& dbc,
                             RuntimeContext& context, FaultMarkLog& fault_marks)
    : dbc_(dbc), context_(context), fault_marks_(fault_marks) {
  build_twins(config);
  link_ = std::make_unique<SocketCanLink>(io, config.can.interface, receive_filters());
  if (context_.clock.realtime()) {
    // can.log's ` T` stamps as the bus saw each frame (candump's), not when sendmmsg returned.
    std::vector<std::uint32_t> own_ids;
    for (const auto& m : dbc_.messages())
      if (m.transmitter != "OBC" && !m.extended) own_ids.push_back(m.id);
    link_->stamp_own_frames(std::move(own_ids), [this](const can::CanFrame& f, double wall_s) { on_echo(f, wall_s); });
  }
  const double bitrate_bit_s = dbc_.bitrate_bit_s() > 0 ? dbc_.bitrate_bit_s() : 500000.0;
  bus_timing_configured_ = config.can.bus_timing;
  if (bus_timing_configured_ != CanBusTiming::kIdeal) {
    // (can.fifo_nodes was checked against the DBC when the config was loaded.)
    bus_model_ = std::make_unique<CanBusTimingModel>(dbc_, config.can.bit_rate_bps > 0.0 ? config.can.bit_rate_bps : bitrate_bit_s,
                                                     fifo_node_names(config.can));
  }
  max_injected_per_step_ =
      static_cast<std::size_t>(std::ceil(bitrate_bit_s * config.simulation.step_s / can_frame_bits(can::CanFrame{})));
  // What the bus can carry in a step (the shortest frames) is what the bridge takes per step.
  link_->receive_budget_frames = std::max<std::size_t>(max_injected_per_step_, 16);
}

CanBusRuntime::~CanBusRuntime() = default;

void CanBusRuntime::build_twins(const BridgeConfig& config) {
  // The CAN entries of the device registry that this run wires, in its order.
  for (const DeviceEntry* device : wired_devices(config))
    if (device->bus == DeviceBus::kCan) {
      twins_.push_back(device->make_can(dbc_, config, device->seed_for(config.simulation.seed), &context_.events));
      twin_ids_.push_back(device->device);
    }
  for (std::size_t i = 0; i < twins_.size(); ++i) {
    twins_[i]->set_setpoint_output(&context_.world.setpoint_output());
    for (std::uint32_t id : twins_[i]->subscribed_ids()) routes_[id].push_back({twins_[i].get(), twin_ids_[i]});
  }

  // The on-board computer's block of 16 IDs, from the IDs it transmits in the DBC.
  bool any = false;
  for (const auto& m : dbc_.messages()) {
    if (m.transmitter != "OBC" || m.extended) continue;
    obc_block_first_ = any ? std::min(obc_block_first_, m.id & ~0xFu) : (m.id & ~0xFu);
    obc_block_last_ = any ? std::max(obc_block_last_, m.id | 0xFu) : (m.id | 0xFu);
    any = true;
  }
}

std::vector<can_filter> CanBusRuntime::receive_filters() const {
  // Only the on-board computer's block reaches us: a flood of unrelated IDs is dropped by
  // the kernel and cannot crowd out the commands.
  std::vector<can_filter> filters;
  for (std::uint32_t base = obc_block_first_; base <= obc_block_last_; base += 16) filters.push_back({base, CAN_SFF_MASK & ~0xFu});
  return filters;
}

std::optional<std::string> CanBusRuntime::open() { return link_->open(); }

void CanBusRuntime::start(bool quiet) {
  quiet_ = quiet;
  // A bench's can0: its bit rate against the DBC's, its controller's state (vcan: nothing to check).
  // Error frames report the controller's state changes: events, the status line, the summary.
  link_->on_controller_state([this](const CanControllerStateTracker::Change& change) {
    const std::string detail =
        fmt::format("{}: {} -> {} ({})", link_->interface(), to_string(change.from), to_string(change.to), change.detail);
    const double t_s = context_.clock.now_s();
    if (change.to == CanControllerState::kBusOff) {
      if (t_s >= next_bus_off_warning_s_) {
        const std::string held =
            bus_off_warnings_held_ > 0 ? fmt::format(" ({} more bus-offs in the second before)", bus_off_warnings_held_) : "";
        fmt::print(stderr, "lauv-hil: warning: {}: the bridge's frames do not reach the bus until the controller restarts{}\n",
                   detail, held);
        bus_off_warnings_held_ = 0;
        next_bus_off_warning_s_ = t_s + 1.0;
      } else {
        ++bus_off_warnings_held_;
      }
    }
    // Rate-limited like the twins' events: a storm costs a bounded number of lines, counted.
    context_.events.event(t_s, "bus", "can_state", detail);
  });
  // The interface's transmit queue full (ENOBUFS): the link's retry queue sends the frame
  // later, in order; it reaches can.log when it went. Beyond the queue's bound: dropped.
  link_->on_sent_later([this](const can::CanFrame& frame) {
    const Clock& clock = context_.clock;
    ++bus_.tx_frames;
    log_sent(frame, clock.wall_now_s(), clock.now_s());
    if (retry_waiting_.empty()) return;
    const WaitingFrame waited = retry_waiting_.front();
    retry_waiting_.pop_front();
    if (waited.replayed) count_replayed(true, waited.t_s);
  });
  link_->on_dropped_later([this](std::size_t frames) {
    for (; frames > 0 && !retry_waiting_.empty(); --frames) {
      if (retry_waiting_.front().replayed) count_replayed(false, retry_waiting_.front().t_s);
      retry_waiting_.pop_front();
    }
  });
  link_->on_retry_overflow([this](std::size_t dropped) {
    context_.events.event(context_.clock.now_s(), "bus", "tx_retry_overflow",
                          fmt::format("{}: {} frames already wait for the interface's full transmit queue: {} dropped, and "
                                      "every further one until it drains (tx_retry_overflow counts them)",
                                      link_->interface(), SocketCanLink::kMaxRetryFrames, dropped));
  });
  const auto info = read_can_interface_info(link_->interface());
  bus_timing_ = choose_bus_timing(bus_timing_configured_, info, link_->interface());
  if (!bus_timing_.classic) bus_model_.reset();
  if (bus_model_) {
    // Each attempt that wins arbitration passes the bus_error faults (at its SOF).
    bus_model_->bus().set_error_source([this](const can::CanFrame& frame, int, double t_start_s) -> std::optional<can::BusErrorType> {
      if (context_.faults == nullptr) return std::nullopt;
      const double wall_s = context_.clock.realtime() ? context_.clock.wall_now_s() : kFastModeEpoch_s + t_start_s;
      return context_.faults->can_bus_error(frame, t_start_s, wall_s);
    });
  }
  const std::string timing_text =
      bus_model_ ? fmt::format("{}: bus timing classic at {:g} bit/s ({}): frames queue per node, arbitrate by ID and take "
                               "their bit times",
                               link_->interface(), bus_model_->bus().bit_rate_bps(), bus_timing_.why)
                 : fmt::format("{}: bus timing ideal ({}): every frame at its own time", link_->interface(), bus_timing_.why);
  if (!quiet) fmt::print(stderr, "lauv-hil: {}\n", timing_text);
  context_.logs.event(0.0, "bus", "bus_timing", timing_text);
  if (info) {
    if (const auto state = parse_can_controller_state(info->state)) link_->controller().set(*state);
    context_.logs.event(0.0, "bus", "can_interface",
                        fmt::format("{}: kind {}, bitrate {} bit/s, state {}, restart-ms {}", link_->interface(),
                                    info->kind.empty() ? "?" : info->kind, info->bitrate_bit_s,
                                    info->state.empty() ? "-" : info->state, info->restart_ms));
    for (const auto& warning : can_interface_warnings(*info, static_cast<long>(dbc_.bitrate_bit_s()), link_->interface())) {
      fmt::print(stderr, "lauv-hil: warning: {}\n", warning);
      context_.logs.event(0.0, "bus", "can_interface_warning", warning);
    }
  }
  link_->start([this](const ReceivedCanFrame& rx) { on_frame(rx); },
               [this](bool up, const std::string& why) {
                 context_.logs.event(context_.clock.now_s(), "bus", up ? "link_up" : "link_down", why);
               },
               // After each received burst: its held frames may be due sooner. (The lines go
               // to the log writer at the wake's end, and at once on a stop.)
               [this] { context_.world.deadlines_changed(); });
}

void CanBusRuntime::close() {
  link_->close();
  if (replay_ && !quiet_)
    fmt::print(stderr, "lauv-hil: replay: {} frames replayed ({} passes started), {} not sent, {} late (> {:g} ms, worst {:.3f} ms)\n",
               replay_counters_.sent, replay_->passes_started(), replay_counters_.not_sent, replay_counters_.late,
               kReplayLate_s * 1e3, replay_counters_.max_late_s * 1e3);
}

void CanBusRuntime::power_on(double step_s) {
  for (std::size_t i = 0; i < twins_.size(); ++i) {
    shim::DeviceWorld w = context_.world.world_for(twin_ids_[i]);
    twins_[i]->run_due(0.0, step_s, w, *this);
  }
}

void CanBusRuntime::on_frame(const ReceivedCanFrame& rx) {
  ++bus_.rx_frames;
  const Clock& clock = context_.clock;
  // Real time: the kernel's receive stamp, and its virtual time; fast mode: virtual now.
  const double stamp_s = clock.realtime() ? rx.wall_time_s : clock.wall_now_s();
  const double t_arrival_s = clock.realtime() ? arrival_time_s(rx.wall_time_s) : clock.now_s();
  context_.logs.can_frame(stamp_s, link_->interface(), rx.frame, true, t_arrival_s);  // received: ` R`
  // It held the bus up to its stamp: ours released before it began had the bus first (the
  // loop may read it late: decide those now), the others wait behind it.
  if (bus_model_) {
    const double t_start_s = t_arrival_s - bus_model_->bus().eof_time_s(rx.frame);
    release_egress(t_start_s);
    bus_model_advance(-std::numeric_limits<double>::infinity(), t_start_s);
    bus_model_->bus().outside_frame(rx.frame, t_arrival_s);
  }
  // The physics has reached t_physics: a command cannot act before it (a late read).
  const double t_physics_s = context_.world.world_for(kNoDevice).truth.time_s;
  faulted_scratch_.clear();
  context_.faults->can_in(rx.frame, t_arrival_s, stamp_s, faulted_scratch_);
  for (const auto& f : faulted_scratch_) {
    if (f.t_s <= t_arrival_s + 1e-12) {
      route_command(f.frame, t_arrival_s, std::max(t_arrival_s, t_physics_s));
    } else {
      TimedFrame held{f.t_s, f.frame};
      held.t_arrival_s = t_arrival_s;
      delayed_ingress_.push(held.t_s, held);
    }
  }
}

// A kernel stamp is CLOCK_REALTIME; the mapping to virtual time holds from the last resync.
// A frame cannot have arrived after it was read: a stamp that maps later (the clock was set
// forward since the resync) is the time it was read. The clock is read only for a stamp later
// than the last reading — once per burst, as a frame read later has a later stamp.
double CanBusRuntime::arrival_time_s(double kernel_stamp_s) {
  const double t_s = context_.clock.virtual_of_wall_s(kernel_stamp_s);
  if (t_s <= read_now_s_) return t_s;
  read_now_s_ = context_.clock.now_s();
  constexpr double kStampSlack_s = 1e-3;  // the two clocks' slew between resyncs, far below this
  if (t_s <= read_now_s_ + kStampSlack_s) return t_s;
  ++bus_.rx_stamps_after_read;
  return read_now_s_;
}

void CanBusRuntime::route_command(const can::CanFrame& frame, double t_arrival_s, double t_effect_s) {
  context_.timing.record_command(t_effect_s - t_arrival_s);
  const auto route = routes_.find(frame.id);
  if (!frame.extended && route != routes_.end()) {
    for (const Route& to : route->second) {
      shim::DeviceWorld w = context_.world.world_for(to.id);
      to.twin->receive(frame, t_effect_s, w);
    }
    context_.world.input_taken(t_effect_s);
    if (!first_command_seen_) {
      first_command_seen_ = true;
      context_.faults->notify("first_command", t_effect_s);
    }
  } else if (dbc_.find_message(frame.id, frame.extended) != nullptr) {
    ++bus_.not_for_a_twin;
  } else {
    ++bus_.unknown_from_obc;
    context_.events.event(t_effect_s, "bus", "bad_frame", fmt::format("unknown ID 0x{:03X} from the OBC's block", frame.id));
  }
}

void CanBusRuntime::begin_step(double) { link_->begin_step(); }

// The physics published the truth of t_s: each twin whose timers fall before the next step
// runs them now, sampling this truth (the sampling moment of a frame due in [t_s, t_s + dt_s)).
void CanBusRuntime::after_step(double t_s, double dt_s) {
  const double t_until_s = t_s + dt_s;
  for (std::size_t i = 0; i < twins_.size(); ++i) {
    // Every device's view every step, due or not: a noise fault draws once per view.
    shim::DeviceWorld w = context_.world.world_for(twin_ids_[i]);
    if (twins_[i]->next_deadline_s() < t_until_s) twins_[i]->run_due(t_s, t_until_s, w, *this);
  }
  faulted_scratch_.clear();
  context_.faults->can_injections(t_s, t_s + dt_s, faulted_scratch_);
  // Injected frames beyond what the bus carries in a step (several floods at once) are
  // clamped here and counted: each fault alone was checked against the bus when added.
  std::size_t injected_this_step = 0;
  for (const auto& f : faulted_scratch_) {
    if (++injected_this_step > max_injected_per_step_) {
      ++bus_.injections_clamped;
      continue;
    }
    TimedFrame injected{f.t_s, f.frame, true};
    injected.fault_id = f.fault_id;
    injected.fault_action = f.action;
    queue_egress(injected);
  }
}

void CanBusRuntime::send(const can::CanFrame& frame, double t_send_s) { queue_egress({t_send_s, frame}); }

void CanBusRuntime::queue_egress(TimedFrame f) {
  if (egress_.size() >= kMaxQueuedFrames) {
    ++bus_.tx_queue_overflow;
    return;
  }
  const double t_s = f.t_s;
  egress_.push(t_s, std::move(f));
}

void CanBusRuntime::set_replay(std::shared_ptr<ReplaySchedule> schedule) {
  replay_ = std::move(schedule);
  replayed_actuators_ = replay_ ? std::make_unique<ReplayedActuators>(dbc_, replay_->nodes()) : nullptr;
}

double CanBusRuntime::next_deadline_s() const {
  double t = egress_.next_time_s();
  if (bus_model_) t = std::min(t, bus_model_->bus().next_deadline_s());
  if (replay_) t = std::min(t, replay_->next_time_s());
  t = std::min(t, delayed_ingress_.next_time_s());
  return t;
}

bool CanBusRuntime::run_due(double t_s) {
  bool did = false;
  log_unconfirmed(false);
  // Commands a delay fault held: they act at their release time (never before the physics).
  const double t_physics_s = context_.world.world_for(kNoDevice).truth.time_s;
  while (delayed_ingress_.next_time_s() <= t_s + 1e-9) {
    const TimedFrame f = delayed_ingress_.pop().second;
    route_command(f.frame, f.t_arrival_s, std::max(f.t_s, t_physics_s));
    did = true;
  }
  release_egress(t_s);
  // At most twice what the bus carries in a step per call (with the twins' frames): a
  // backlog goes out over the next wakes (due at once), with the loop's other work in between.
  const std::size_t max_frames = 2 * std::max<std::size_t>(max_injected_per_step_, 32);
  // Recorded frames: as they were (no faults: those act on twins), in the same batch. A
  // replayed actuator node's status moves the simulated actuator from the frame's time on.
  while (replay_ && replay_->next_time_s() <= t_s && outgoing_.size() < max_frames) {
    TimedFrame f{replay_->next_time_s(), replay_->next_frame(), true};
    f.replayed = true;
    replay_->pop();
    sim::ActuatorSetpoints setpoints = context_.world.world_for(kNoDevice).setpoints;
    if (replayed_actuators_->apply(f.frame, setpoints)) {
      ++replay_counters_.actuator_updates;
      const double t_effect_s = std::max(f.t_s, t_physics_s);
      context_.world.setpoint_output().set_setpoints({setpoints.propeller_rpm, setpoints.fin_angles_rad}, t_effect_s);
      context_.world.input_taken(t_effect_s);
    }
    to_bus(f);
  }
  bus_model_advance(t_s, t_s);
  did = did || !outgoing_.empty();
  flush_outgoing();
  return did;
}

// The twins' frames due by t_s leave their devices: faults act on them here (dropped, held,
// copied or altered), then they go to the bus (to_bus). A backlog beyond twice what the bus
// carries in a step goes over the next wakes.
void CanBusRuntime::release_egress(double t_s) {
  const Clock& clock = context_.clock;
  const double send_wall_s = clock.wall_now_s();
  const std::size_t max_frames = 2 * std::max<std::size_t>(max_injected_per_step_, 32);
  while (egress_.next_time_s() <= t_s && outgoing_.size() < max_frames) {
    const TimedFrame f = egress_.pop().second;
    if (f.faults_applied) {
      to_bus(f);
      continue;
    }
    // Faults act when the frame would leave the device: dropped, held, copied or altered here.
    faulted_scratch_.clear();
    context_.faults->can_out(f.frame, f.t_s, clock.realtime() ? send_wall_s : kFastModeEpoch_s + f.t_s, faulted_scratch_);
    for (const auto& o : faulted_scratch_) {
      TimedFrame g{o.t_s, o.frame, true};
      g.fault_id = o.fault_id;
      g.fault_action = o.action;
      if (o.t_s <= f.t_s) {
        to_bus(g);
      } else {
        queue_egress(g);
      }
    }
  }
}

void CanBusRuntime::to_bus(const TimedFrame& f) {
  if (!bus_model_) {
    outgoing_.push_back(f);
    return;
  }
  const std::uint64_t tag = next_bus_tag_++;
  // A node whose queue is full (bus-off for long) refuses the frame, counted in its status.
  if (bus_model_->bus().release(f.replayed ? bus_model_->replay_node() : bus_model_->node_of(f.frame), f.frame, f.t_s, tag))
    on_bus_.emplace(tag, f);
  else if (f.replayed)
    count_replayed(false, f.t_s);
}

// The frames whose EOF has come by t_s go to the socket, stamped with it. Arbitration is
// decided only as far as every release that could still win it is known: before
// t_decided_until_s (real time: now; fast mode: the next step's end, to which the twins have
// queued their frames; beyond it their next timers and the on-board side's commands may still
// release a frame that would win), and before the next frame waiting in egress_.
void CanBusRuntime::bus_model_advance(double t_s, double t_decided_until_s) {
  if (!bus_model_) return;
  double t_known_s = std::min(t_decided_until_s, egress_.next_time_s());
  if (replay_) t_known_s = std::min(t_known_s, replay_->next_time_s());
  transmissions_.clear();
  bus_model_->bus().advance(t_s, t_known_s, transmissions_);
  for (const auto& t : transmissions_) {
    if (t.error) {  // a failed attempt: its error frame in the logs; the frame is queued again
      bus_model_->record(t);
      log_bus_error(t);
      continue;
    }
    auto it = on_bus_.find(t.tag);
    if (it == on_bus_.end()) continue;
    TimedFrame f = it->second;
    on_bus_.erase(it);
    f.t_s = t.t_eof_s;
    bus_model_->record(t);
    outgoing_.push_back(f);
  }
  node_events_.clear();
  bus_model_->bus().take_events(node_events_);
  for (const auto& e : node_events_) log_node_state(e);
}

// candump -e's view of the bus: the error frame a controller reports for the failed attempt
// (with the sending node's counters), stamped at the end of its error frame.
void CanBusRuntime::log_bus_error(const CanTransmission& t) {
  const double stamp_s = context_.clock.realtime() ? context_.clock.wall_now_s() : kFastModeEpoch_s + t.t_eof_s;
  context_.logs.can_frame(stamp_s, link_->interface(), can::bus_error_frame(*t.error, t.tec, t.rec), true, t.t_eof_s);
}

void CanBusRuntime::log_node_state(const CanNodeEvent& e) {
  const std::string& node = bus_model_->bus().node_name(e.node);
  const char* kind = e.to == CanNodeState::kBusOff        ? "can_bus_off"
                     : e.to == CanNodeState::kErrorPassive ? "can_error_passive"
                                                           : "can_error_active";
  context_.events.event(e.t_s, node, kind,
                        fmt::format("{} controller {} -> {} (TEC {}, REC {}){}", node, to_string(e.from), to_string(e.to), e.tec,
                                    e.rec,
                                    e.to == CanNodeState::kBusOff ? ": it sends nothing until 128 x 11 recessive bits"
                                    : e.from == CanNodeState::kBusOff ? ": recovered after 128 x 11 recessive bits"
                                                                      : ""));
  if (e.to == CanNodeState::kErrorActive && e.from != CanNodeState::kBusOff) return;  // candump -e has no frame for it
  const can::ControllerStateFrame change = e.to == CanNodeState::kBusOff        ? can::ControllerStateFrame::kBusOff
                                           : e.to == CanNodeState::kErrorPassive ? can::ControllerStateFrame::kErrorPassive
                                                                                 : can::ControllerStateFrame::kRestarted;
  const double stamp_s = context_.clock.realtime() ? context_.clock.wall_now_s() : kFastModeEpoch_s + e.t_s;
  context_.logs.can_frame(stamp_s, link_->interface(), can::controller_state_frame(change, e.tec, e.rec), true, e.t_s);
}

void CanBusRuntime::flush_outgoing() {
  if (outgoing_.empty()) return;
  const Clock& clock = context_.clock;
  // One clock read and one sendmmsg() per batch, not per frame: a flood costs the bus's
  // frames, not a system call each.
  outgoing_frames_.clear();
  for (const auto& f : outgoing_) outgoing_frames_.push_back(f.frame);
  link_->send_many(outgoing_frames_, outgoing_sent_);
  const double stamp_s = clock.realtime() ? Clock::realtime_now_s() : 0.0;
  const double now_s = clock.realtime() ? clock.now_s() : 0.0;
  for (std::size_t i = 0; i < outgoing_.size(); ++i) {
    const TimedFrame& f = outgoing_[i];
    const double frame_stamp_s = clock.realtime() ? stamp_s : kFastModeEpoch_s + f.t_s;
    // Actual send (wall, as virtual time) against the frame's nominal time.
    context_.timing.record_frame_send(clock.realtime() ? now_s - f.t_s : 0.0);
    if (outgoing_sent_[i] == SocketCanLink::kSent) {
      ++bus_.tx_frames;
      log_sent(f.frame, frame_stamp_s, clock.realtime() ? now_s : f.t_s);
    }
    if (outgoing_sent_[i] == SocketCanLink::kQueued) retry_waiting_.push_back({f.replayed, f.t_s});
    else if (f.replayed) count_replayed(outgoing_sent_[i] == SocketCanLink::kSent, f.t_s);
    if (f.fault_action != nullptr) {
      const FaultEngine::Entry* e = context_.faults->find(f.fault_id);
      fault_marks_.can(frame_stamp_s, f.t_s, link_->interface(), f.frame, true, f.fault_action, f.fault_id, e ? e->spec.name : "?");
    }
  }
  outgoing_.clear();
}

void CanBusRuntime::log_sent(const can::CanFrame& frame, double send_stamp_s, double t_sim_s) {
  if (!context_.clock.realtime() || !link_->up()) {
    if (context_.clock.realtime()) ++bus_.tx_stamped_at_send;
    context_.logs.can_frame(send_stamp_s, link_->interface(), frame, false, t_sim_s);
    return;
  }
  if (awaiting_echo_.size() >= kMaxAwaitingEcho) {  // copies that stopped coming: the oldest goes as sent
    const AwaitingEcho& oldest = awaiting_echo_.front();
    ++bus_.tx_stamped_at_send;
    context_.logs.can_frame(oldest.send_stamp_s, link_->interface(), oldest.frame, false, oldest.t_sim_s);
    awaiting_echo_.pop_front();
  }
  awaiting_echo_.push_back({frame, send_stamp_s, t_sim_s, Clock::monotonic_now_ns()});
}

namespace {
bool same_frame(const can::CanFrame& a, const can::CanFrame& b) {
  return a.id == b.id && a.extended == b.extended && a.remote == b.remote && a.len == b.len &&
         std::equal(a.data.begin(), a.data.begin() + a.len, b.data.begin());
}
}  // namespace

// The copies come in the order the frames went; the frames before the one a copy matches had
// none (an ID the socket's filters do not pass back: a fault's frame) and are logged as sent.
// A copy that matches nothing waiting (its frame already logged at its send time after a
// stall) is counted and dropped.
void CanBusRuntime::on_echo(const can::CanFrame& frame, double wall_time_s) {
  const auto match = std::find_if(awaiting_echo_.begin(), awaiting_echo_.end(),
                                  [&](const AwaitingEcho& a) { return same_frame(a.frame, frame); });
  if (match == awaiting_echo_.end()) {
    ++bus_.tx_echoes_unmatched;
    return;
  }
  for (auto it = awaiting_echo_.begin(); it != match; ++it) {
    ++bus_.tx_stamped_at_send;
    context_.logs.can_frame(it->send_stamp_s, link_->interface(), it->frame, false, it->t_sim_s);
  }
  ++bus_.tx_stamped_by_bus;
  context_.logs.can_frame(wall_time_s, link_->interface(), match->frame, false, match->t_sim_s);
  awaiting_echo_.erase(awaiting_echo_.begin(), match + 1);
}

void CanBusRuntime::log_unconfirmed(bool all) {
  if (awaiting_echo_.empty()) return;
  const std::int64_t now_ns = Clock::monotonic_now_ns();
  while (!awaiting_echo_.empty() &&
         (all || now_ns - awaiting_echo_.front().sent_ns > static_cast<std::int64_t>(kEchoTimeout_s * 1e9))) {
    const AwaitingEcho& f = awaiting_echo_.front();
    ++bus_.tx_stamped_at_send;
    context_.logs.can_frame(f.send_stamp_s, link_->interface(), f.frame, false, f.t_sim_s);
    awaiting_echo_.pop_front();
  }
}

std::optional<nlohmann::ordered_json> CanBusRuntime::replay_status() const {
  if (!replay_) return std::nullopt;
  const auto waiting = std::count_if(retry_waiting_.begin(), retry_waiting_.end(), [](const WaitingFrame& w) { return w.replayed; });
  return nlohmann::ordered_json{{"nodes", replay_->nodes()},
                                {"pass", replay_->passes_started()},
                                {"frames_per_pass", replay_->entries().size()},
                                {"replayed_frames", replay_counters_.sent},
                                {"not_sent", replay_counters_.not_sent},
                                {"waiting", waiting},
                                {"late", replay_counters_.late},
                                {"max_late_s", replay_counters_.max_late_s},
                                {"actuator_updates", replay_counters_.actuator_updates}};
}

// A recorded frame went (at once or from the retry queue: in order either way), or never did.
void CanBusRuntime::count_replayed(bool sent, double t_s) {
  if (!sent) {
    ++replay_counters_.not_sent;
    return;
  }
  ++replay_counters_.sent;
  const Clock& clock = context_.clock;
  const double late_s = clock.realtime() ? clock.now_s() - t_s : 0.0;
  if (late_s > kReplayLate_s) ++replay_counters_.late;
  replay_counters_.max_late_s = std::max(replay_counters_.max_late_s, late_s);
}

void CanBusRuntime::describe_devices(FaultRunInfo& info) {
  info.can_interface = link_->interface();
  // By their registry ids (can/ahrs): fault targets resolve to these.
  for (std::size_t i = 0; i < twins_.size(); ++i) {
    info.can_devices.push_back(to_string(twin_ids_[i]));
    info.can_nodes.push_back(twins_[i]->node());
  }
  if (dbc_.bitrate_bit_s() > 0) info.can_bitrate_bit_s = dbc_.bitrate_bit_s();
  info.can_bus_model = bus_model_ != nullptr;
}

bool CanBusRuntime::reset_device(DeviceId device, double t_s) {
  bool found = false;
  for (std::size_t i = 0; i < twins_.size(); ++i)
    if (twin_ids_[i] == device) {
      twins_[i]->reset(t_s);
      found = true;
    }
  return found;
}

void CanBusRuntime::add_totals(StatusTotals& totals) const {
  totals.has_can = true;
  totals.can_up = link_->up();
  totals.can_state = to_string(link_->controller().state());
  totals.can_tx_retried += link_->counters().tx_retried;
  totals.rx_frames += bus_.rx_frames;
  totals.tx_frames += bus_.tx_frames;
  totals.bad_frames += bus_.unknown_from_obc;
  for (const auto& t : twins_) totals.bad_frames += t->counters().bad_frames();
  totals.can_rx_kernel_overflow += link_->counters().rx_kernel_overflow;
  totals.can_tx_dropped += link_->counters().tx_dropped + bus_.tx_queue_overflow + bus_.injections_clamped;
}

void CanBusRuntime::devices_json(nlohmann::ordered_json& list) const {
  for (std::size_t i = 0; i < twins_.size(); ++i) {
    const shim::CanDeviceTwin* t = twins_[i].get();
    const auto& c = t->counters();
    list.push_back({{"id", to_string(twin_ids_[i])},
                    {"bus", "can"},
                    {"state", t->state() == shim::NodeState::kOperational ? "operational"
                              : t->state() == shim::NodeState::kBooting   ? "booting"
                                                                          : "error"},
                    {"health", shim::to_string(t->health())},
                    {"link", fmt::format("{} {}", link_->interface(), link_->up() ? "up" : "down")},
                    {"name", t->name()},
                    {"node", t->node()},
                    {"frames_in", c.frames_in},
                    {"frames_out", c.frames_out},
                    {"bad_frames", c.bad_frames()}});
  }
}

void CanBusRuntime::links_json(nlohmann::ordered_json& list) const {
  const auto& c = link_->counters();
  list.push_back({{"name", "can"},
                  {"interface", link_->interface()},
                  {"up", link_->up()},
                  {"controller_state", to_string(link_->controller().state())},
                  {"error_frames", link_->controller().error_frames()},
                  {"bus_off", link_->controller().bus_off_count()},
                  {"rx_frames", bus_.rx_frames},
                  {"tx_frames", bus_.tx_frames},
                  {"tx_dropped", c.tx_dropped},
                  {"tx_retried", c.tx_retried},
                  {"tx_retry_overflow", c.tx_retry_overflow},
                  {"tx_retry_waiting", link_->retry_waiting()},
                  {"link_losses", c.link_losses},
                  {"rx_errors", c.rx_errors},
                  {"rx_kernel_overflow", c.rx_kernel_overflow},
                  {"rx_budget_deferrals", c.rx_budget_deferrals},
                  {"tx_queue_overflow", bus_.tx_queue_overflow},
                  {"injections_clamped", bus_.injections_clamped},
                  {"bus_timing", bus_timing_json()}});
}

nlohmann::ordered_json CanBusRuntime::bus_timing_json() const {
  if (!bus_model_) return {{"mode", "ideal"}, {"why", bus_timing_.why}};
  return bus_model_->json(bus_timing_, context_.world.world_for(kNoDevice).truth.time_s);
}

void CanBusRuntime::summary_json(nlohmann::ordered_json& j) const {
  j["bus"] = {{"interface", link_->interface()},
              {"rx_frames", bus_.rx_frames},
              {"tx_frames", bus_.tx_frames},
              {"tx_dropped", link_->counters().tx_dropped},
              {"tx_retried", link_->counters().tx_retried},
              {"tx_retry_overflow", link_->counters().tx_retry_overflow},
              {"unknown_from_obc", bus_.unknown_from_obc},
              {"not_for_a_twin", bus_.not_for_a_twin},
              {"link_losses", link_->counters().link_losses},
              {"controller_state", to_string(link_->controller().state())},
              {"error_frames", link_->controller().error_frames()},
              {"bus_off", link_->controller().bus_off_count()},
              {"reopens", link_->counters().reopens},
              {"rx_errors", link_->counters().rx_errors},
              {"rx_kernel_overflow", link_->counters().rx_kernel_overflow},
              {"rx_budget_deferrals", link_->counters().rx_budget_deferrals},
              {"tx_queue_overflow", bus_.tx_queue_overflow},
              {"injections_clamped", bus_.injections_clamped},
              {"bus_timing", bus_timing_json()}};
  if (context_.clock.realtime()) {
    j["bus"]["rx_stamps_after_read"] = bus_.rx_stamps_after_read;
    j["bus"]["tx_stamped_by_bus"] = bus_.tx_stamped_by_bus;
    j["bus"]["tx_stamped_at_send"] = bus_.tx_stamped_at_send;
    j["bus"]["tx_echoes_unmatched"] = bus_.tx_echoes_unmatched;
  }
  if (replay_) {
    const ReplaySkipped& skipped = replay_->skipped();
    j["replay"] = {{"file", replay_->source()},
                   {"log_interface", replay_->interface()},
                   {"nodes", replay_->nodes()},
                   {"loop", replay_->loop()},
                   {"frames_per_pass", replay_->entries().size()},
                   {"passes", replay_->passes_started()},
                   {"replayed_frames", replay_counters_.sent},
                   {"not_sent", replay_counters_.not_sent},
                   {"waiting", replay_status()->at("waiting")},
                   {"late", replay_counters_.late},
                   {"late_threshold_s", kReplayLate_s},
                   {"max_late_s", replay_counters_.max_late_s},
                   {"actuator_updates", replay_counters_.actuator_updates},
                   {"skipped", {{"other_nodes", skipped.other_nodes},
                                {"by_node", skipped.by_node},
                                {"unknown_id", skipped.unknown_id},
                                {"remote", skipped.remote},
                                {"other_interface", skipped.other_interface},
                                {"bad_lines", skipped.bad_lines}}}};
  }
  for (const auto& t : twins_) {
    const auto& c = t->counters();
    j["devices"][t->name()] = {{"state", static_cast<int>(t->state())},  {"frames_in", c.frames_in},
                               {"frames_out", c.frames_out},             {"wrong_length", c.wrong_length},
                               {"bad_crc", c.bad_crc},                   {"stale", c.stale},
                               {"ignored_while_booting", c.ignored_while_booting}, {"lost_commands", c.lost_commands}};
  }
}

}  // namespace lauv::bridge
