#include "can_twin.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace lauv::shim {

CanDeviceTwin::CanDeviceTwin(std::string name, std::string node, const can::Database& dbc,
                             const DeviceCommonParams& common, std::uint64_t seed, EventSink* events)
    : DeviceTwin(std::move(name), events),
      node_(std::move(node)),
      dbc_(dbc),
      common_(common),
      random_(seed),
      heartbeat_{&dbc.message(node_ + "_Heartbeat"), common.heartbeat_period_s, common.heartbeat_period_s} {
  if (const can::NodeDef* n = dbc.find_node(node_); n != nullptr && n->node_number) node_number_ = *n->node_number;
  // Subscribe to every message of the on-board computer that names this node as a receiver.
  for (const auto& m : dbc.messages()) {
    if (m.transmitter == node_) continue;
    const bool for_us = std::any_of(m.signals.begin(), m.signals.end(), [&](const can::SignalDef& s) {
      return std::find(s.receivers.begin(), s.receivers.end(), node_) != s.receivers.end();
    });
    if (for_us) subscribed_ids_.push_back(m.id);
  }
  node_command_ = dbc.find_message("OBC_NodeCmd");
  reset(0.0);
}

void CanDeviceTwin::add_periodic(const std::string& message_name, std::optional<double> period_s) {
  const can::MessageDef& m = dbc_.message(message_name);
  double period = period_s.value_or(m.cycle_time_ms ? *m.cycle_time_ms / 1000.0 : 0.0);
  if (period <= 0.0) throw std::invalid_argument(fmt::format("{}: {} has no GenMsgCycleTime in {}", name(), message_name, dbc_.source()));
  periodic_.push_back(Periodic{&m, period, period});
  periodic_.back().next_nominal_s = power_on_s_ + common_.boot_time_s + period;
}

void CanDeviceTwin::reset(double t_s) {
  power_on_s_ = t_s;
  state_ = common_.boot_time_s > 0.0 ? NodeState::kBooting : NodeState::kOperational;
  // A real MCU starts its timers at boot: the first heartbeat goes out at once, the data
  // messages one period after the boot phase.
  heartbeat_.next_nominal_s = t_s;
  for (auto& p : periodic_) {
    p.period_s = p.default_period_s;
    p.next_nominal_s = t_s + common_.boot_time_s + p.period_s;
  }
  for (auto& [id, rx] : receivers_) rx.reset();
  on_reset(t_s);
  log_event(t_s, "boot", fmt::format("booting for {:.3f} s", common_.boot_time_s));
}

DeviceHealth CanDeviceTwin::health() const {
  switch (state_) {
    case NodeState::kBooting: return DeviceHealth::kBooting;
    case NodeState::kOperational: return DeviceHealth::kNormal;
    case NodeState::kError: return DeviceHealth::kError;
  }
  return DeviceHealth::kFailure;
}

double CanDeviceTwin::jitter_s() {
  return common_.timer_jitter_s > 0.0 ? (2.0 * random_.uniform() - 1.0) * common_.timer_jitter_s : 0.0;
}

void CanDeviceTwin::receive(const can::CanFrame& frame, double t_s, const DeviceWorld& world) {
  const can::MessageDef* m = dbc_.find_message(frame.id, frame.extended);
  if (m == nullptr) return;  // the bridge only routes known IDs
  const can::E2eVerdict verdict = receivers_[frame.id].check(*m, frame);
  counters_.lost_commands = 0;
  for (const auto& [id, rx] : receivers_) counters_.lost_commands += rx.lost_frames();
  if (verdict != can::E2eVerdict::kOk) {
    switch (verdict) {
      case can::E2eVerdict::kWrongLength: ++counters_.wrong_length; break;
      case can::E2eVerdict::kBadCrc: ++counters_.bad_crc; break;
      case can::E2eVerdict::kStale: ++counters_.stale; break;
      case can::E2eVerdict::kOk: break;
    }
    log_event(t_s, "bad_frame", fmt::format("{} (0x{:03X}, len {}): {}", m->name, frame.id, frame.len, can::to_string(verdict)));
    return;
  }
  if (m == node_command_) {
    handle_node_command(frame, t_s);
    return;
  }
  if (!operational()) {
    ++counters_.ignored_while_booting;
    return;
  }
  ++counters_.frames_in;
  on_command(*m, frame, t_s, world);
}

void CanDeviceTwin::handle_node_command(const can::CanFrame& frame, double t_s) {
  const auto target = static_cast<int>(can::decode(node_command_->signal("TargetNode"), frame.data.data()));
  if (target != node_number_ && target != 255) return;
  const auto command = static_cast<int>(can::decode(node_command_->signal("Command"), frame.data.data()));
  if (command == 1) {
    log_event(t_s, "reset", "node command");
    reset(t_s);
  } else if (command == 2) {
    const double period = can::decode(node_command_->signal("ReportPeriod"), frame.data.data());
    for (auto& p : periodic_) {
      p.period_s = period > 0.0 ? period : p.default_period_s;
      p.next_nominal_s = t_s + p.period_s;
    }
    log_event(t_s, "report_period", period > 0.0 ? fmt::format("{:.3f} s", period) : std::string("default"));
  } else {
    log_event(t_s, "bad_frame", fmt::format("OBC_NodeCmd: unknown command {}", command));
  }
}

void CanDeviceTwin::emit_due(Periodic& p, double t_end_s, const DeviceWorld& world, TwinOutput& out, bool data) {
  while (p.next_nominal_s < t_end_s - 1e-12) {
    const double t_send = std::max(0.0, p.next_nominal_s + jitter_s());
    can::CanFrame frame = can::make_frame(*p.message);
    if (data) {
      fill_periodic(p, t_send, world, frame);
    } else {
      can::encode(p.message->signal("State"), static_cast<double>(state_), frame.data.data());
      can::encode(p.message->signal("Uptime"), std::floor(std::max(0.0, p.next_nominal_s - power_on_s_)), frame.data.data());
    }
    can::seal(*p.message, frame, p.counter++);
    out.send(frame, t_send);
    ++counters_.frames_out;
    p.next_nominal_s += p.period_s;  // on the nominal grid: the jitter never accumulates
  }
}

void CanDeviceTwin::send_event_frame(const can::MessageDef& message, can::CanFrame& frame, double t_send_s, TwinOutput& out) {
  can::seal(message, frame, event_counters_[message.id]++);
  out.send(frame, t_send_s);
  ++counters_.frames_out;
}

double CanDeviceTwin::next_deadline_s() const {
  double t = heartbeat_.next_nominal_s;
  if (state_ == NodeState::kBooting) return std::min(t, power_on_s_ + common_.boot_time_s);
  if (!operational()) return t;
  for (const auto& p : periodic_) t = std::min(t, p.next_nominal_s);
  return std::min(t, own_deadline_s());
}

void CanDeviceTwin::run_due(double t_s, double t_until_s, const DeviceWorld& world, TwinOutput& out) {
  if (state_ == NodeState::kBooting && t_s >= power_on_s_ + common_.boot_time_s - 1e-12) {
    state_ = NodeState::kOperational;
    log_event(t_s, "operational", "");
  }
  emit_due(heartbeat_, t_until_s, world, out, false);
  if (!operational()) return;
  on_due(t_s, t_until_s, world, out);
  for (auto& p : periodic_) emit_due(p, t_until_s, world, out, true);
}

}  // namespace lauv::shim
