// Faults on CAN frames: in the order the faults were added, each active fault that matches
// a frame may drop, hold, copy or alter it.
#include <algorithm>
#include <cmath>

#include "e2e.h"
#include "fault_engine.h"

namespace lauv::bridge {

std::string FaultEngine::transmitter_device(std::uint32_t id) const {
  const can::MessageDef* m = dbc_.find_message(id);
  return m == nullptr ? std::string() : can_device_of_node(m->transmitter);
}

bool FaultEngine::receiver_is(std::uint32_t id, const std::string& device) const {
  const can::MessageDef* m = dbc_.find_message(id);
  if (m == nullptr) return false;
  for (const auto& s : m->signals)
    for (const auto& r : s.receivers)
      if (can_device_of_node(r) == device) return true;
  return false;
}

bool FaultEngine::is_heartbeat(std::uint32_t id) const {
  const can::MessageDef* m = dbc_.find_message(id);
  return m != nullptr && m->name.size() > 10 && m->name.compare(m->name.size() - 10, 10, "_Heartbeat") == 0;
}

bool FaultEngine::matches_can(const Entry& e, const can::CanFrame& frame, bool to_onboard) const {
  if (e.state != FaultState::kActive || !is_link_fault(e.spec.kind)) return false;
  const auto& t = e.spec.target;
  if (!t.link.empty() && t.link != "can" && t.link != run_.can_interface) return false;
  const auto dir = t.direction;
  if (dir == FaultDirection::kToOnboard && !to_onboard) return false;
  if (dir == FaultDirection::kFromOnboard && to_onboard) return false;
  if (!t.can_ids.empty() && std::find(t.can_ids.begin(), t.can_ids.end(), frame.id) == t.can_ids.end()) return false;
  if (!t.where_signal.empty()) {
    const can::MessageDef* m = dbc_.find_message(frame.id, frame.extended);
    const can::SignalDef* sig = m ? m->find_signal(t.where_signal) : nullptr;
    if (sig == nullptr || std::abs(can::decode(*sig, frame.data.data()) - t.where_value) > 0.5 * std::abs(sig->factor)) return false;
  }
  if (!t.device.empty()) {
    // A device's frames are the ones it sends (to the on-board side) or receives (from it).
    if (to_onboard ? transmitter_device(frame.id) != t.device : !receiver_is(frame.id, t.device)) return false;
  }
  return true;
}

bool FaultEngine::hits(Entry& e) {
  ++e.matched;
  const auto& p = e.spec.params;
  if (p.every_nth > 0) return e.matched % static_cast<std::uint64_t>(p.every_nth) == 0;
  return p.probability >= 1.0 || e.random.uniform() < p.probability;
}

void FaultEngine::mark_can(const Entry& e, const can::CanFrame& frame, bool to_onboard, const char* action,
                           const can::CanFrame* original) {
  marks_.can(wall_now_s_, t_now_s_, run_.can_interface, frame, to_onboard, action, e.id, e.spec.name, original);
}

void FaultEngine::alter_can(Entry& e, can::CanFrame& f) {
  const auto& p = e.spec.params;
  const can::MessageDef* m = dbc_.find_message(f.id, f.extended);
  switch (e.spec.kind) {
    case FaultKind::kCorrupt:
      if (p.corrupt_mode == "bits") {
        const int payload_bits = std::max(1, 8 * f.len);
        for (int i = 0; i < p.bits; ++i) {
          const auto bit = static_cast<int>(e.random.uniform() * payload_bits);
          f.data[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1u << (bit % 8));
        }
      } else if (p.corrupt_mode == "crc") {
        const can::SignalDef* crc = m ? m->find_signal("Crc") : nullptr;
        if (crc != nullptr) {
          const auto good = can::decode_raw(*crc, f.data.data());
          can::encode_raw(*crc, (good + 1 + static_cast<std::int64_t>(e.random.uniform() * 254)) & 0xFF, f.data.data());
        } else {
          f.data[f.len > 0 ? static_cast<std::size_t>(f.len - 1) : 0] ^= 0xFF;
        }
      } else {  // dlc, truncate: the frame arrives with another length
        const int len = p.dlc >= 0 ? p.dlc : (p.keep_bytes >= 0 ? std::min(p.keep_bytes, 8) : std::max(0, f.len - 1));
        f.len = static_cast<std::uint8_t>(len);
      }
      break;
    case FaultKind::kSignal:
      if (m != nullptr) {
        if (const can::SignalDef* sig = m->find_signal(e.spec.params.signal)) {
          const double v = p.set_value ? *p.set_value : can::decode(*sig, f.data.data()) + p.offset;
          can::encode(*sig, v, f.data.data());
          const can::SignalDef* counter = m->find_signal("Counter");
          can::seal(*m, f, counter ? static_cast<std::uint8_t>(can::decode_raw(*counter, f.data.data())) : 0);
        }
      }
      break;
    case FaultKind::kCounter:
      if (m != nullptr) {
        if (const can::SignalDef* counter = m->find_signal("Counter")) {
          const int now = static_cast<int>(can::decode_raw(*counter, f.data.data()));
          auto [base, fresh] = e.counter_base.try_emplace(f.id, now);
          const std::uint64_t k = e.counter_frames[f.id]++;
          int value = now;
          if (p.counter_mode == "freeze") value = base->second;
          if (p.counter_mode == "reset") value = now - base->second;  // restarts at 0 at activation
          if (p.counter_mode == "skip") value = base->second + static_cast<int>(k % 16) * p.skip;
          can::seal(*m, f, static_cast<std::uint8_t>(((value % 16) + 16) % 16));
          (void)fresh;
        }
      }
      break;
    default: break;
  }
}

void FaultEngine::can_out(const can::CanFrame& frame, double t_s, double wall_s, std::vector<FaultedFrame>& out) {
  t_now_s_ = t_s;
  wall_now_s_ = wall_s;
  FaultedFrame current{frame, t_s, 0, nullptr};
  if (active_count_ == 0) {
    out.push_back(current);
    return;
  }
  std::vector<FaultedFrame> extra;
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive) continue;
    const FaultKind k = e.spec.kind;
    if (k == FaultKind::kBusOff) {
      if (!e.spec.target.link.empty() && e.spec.target.link != "can" && e.spec.target.link != run_.can_interface) continue;
      ++e.frames_touched;
      mark_can(e, current.frame, true, "bus_off");
      return;
    }
    const auto& ids = e.spec.target.can_ids;
    if ((k == FaultKind::kSilence || k == FaultKind::kDropout) && e.spec.target.device == transmitter_device(frame.id) &&
        (ids.empty() || std::find(ids.begin(), ids.end(), frame.id) != ids.end())) {
      if (k == FaultKind::kDropout && is_heartbeat(frame.id)) continue;
      ++e.frames_touched;
      mark_can(e, current.frame, true, k == FaultKind::kSilence ? "silenced" : "dropout");
      return;
    }
    if (k == FaultKind::kFrozen && e.spec.target.device == transmitter_device(frame.id) && !is_heartbeat(frame.id)) {
      // A stuck CAN sensor repeats its last reading exactly (its own noise stops too); only
      // its E2E counter goes on, and the frame is sealed again.
      const auto [stuck, first] = e.frozen_frames.try_emplace(frame.id, current.frame);
      if (!first) {
        const can::MessageDef* m = dbc_.find_message(frame.id, frame.extended);
        const can::SignalDef* counter = m ? m->find_signal("Counter") : nullptr;
        const auto value = counter ? static_cast<std::uint8_t>(can::decode_raw(*counter, current.frame.data.data())) : std::uint8_t{0};
        current.frame.data = stuck->second.data;
        if (m != nullptr) can::seal(*m, current.frame, value);
        ++e.frames_touched;
        mark_can(e, current.frame, true, "frozen");
      }
      continue;
    }
    if (!matches_can(e, current.frame, true) || k == FaultKind::kSilence || k == FaultKind::kDropout) continue;
    switch (k) {
      case FaultKind::kDrop:
        if (hits(e)) {
          ++e.frames_touched;
          mark_can(e, current.frame, true, "dropped");
          return;
        }
        break;
      case FaultKind::kCorrupt:
      case FaultKind::kSignal:
      case FaultKind::kCounter:
        if (k == FaultKind::kCounter || hits(e)) {
          const can::CanFrame original = current.frame;
          alter_can(e, current.frame);
          ++e.frames_touched;
          mark_can(e, current.frame, true, k == FaultKind::kCorrupt ? "corrupted" : "altered", &original);
        }
        break;
      case FaultKind::kDuplicate:
        if (hits(e)) {
          ++e.frames_touched;
          for (int i = 0; i < e.spec.params.copies; ++i) extra.push_back({current.frame, current.t_s, e.id, "duplicated"});
        }
        break;
      case FaultKind::kDelay: {
        const auto& p = e.spec.params;
        double t = current.t_s + p.delay_s + p.jitter_s * e.random.uniform();
        if (p.keep_order) {
          double& last = e.last_delayed_s[current.frame.id];
          t = std::max(t, last);
          last = t;
        }
        current.t_s = t;
        current.fault_id = e.id;
        current.action = "delayed";
        ++e.frames_touched;
        break;
      }
      case FaultKind::kReorder:
        if (e.held) {
          FaultedFrame earlier = *e.held;
          e.held.reset();
          earlier.t_s = current.t_s;
          ++e.frames_touched;
          out.push_back(current);
          for (const auto& x : extra) out.push_back(x);
          out.push_back(earlier);  // after the later frame: the pair arrives swapped
          return;
        }
        if (hits(e)) {
          e.held = current;
          e.held->fault_id = e.id;
          e.held->action = "reordered";
          return;
        }
        break;
      default: break;
    }
  }
  out.push_back(current);
  for (const auto& x : extra) out.push_back(x);
}

void FaultEngine::can_in(const can::CanFrame& frame, double t_s, double wall_s, std::vector<FaultedFrame>& out) {
  t_now_s_ = t_s;
  wall_now_s_ = wall_s;
  FaultedFrame current{frame, t_s, 0, nullptr};
  if (active_count_ == 0) {
    out.push_back(current);
    return;
  }
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive) continue;
    const FaultKind k = e.spec.kind;
    if (k == FaultKind::kBusOff) {
      ++e.frames_touched;
      mark_can(e, frame, false, "bus_off");
      return;
    }
    if (!matches_can(e, current.frame, false)) continue;
    switch (k) {
      case FaultKind::kDrop:
        if (hits(e)) {
          ++e.frames_touched;
          mark_can(e, frame, false, "dropped");
          return;
        }
        break;
      case FaultKind::kCorrupt:
      case FaultKind::kSignal:
        if (hits(e)) {
          const can::CanFrame original = current.frame;
          alter_can(e, current.frame);
          ++e.frames_touched;
          mark_can(e, current.frame, false, k == FaultKind::kCorrupt ? "corrupted" : "altered", &original);
        }
        break;
      case FaultKind::kDelay: {
        const auto& p = e.spec.params;
        current.t_s += p.delay_s + p.jitter_s * e.random.uniform();
        ++e.frames_touched;
        mark_can(e, frame, false, "delayed");
        break;
      }
      case FaultKind::kDuplicate:
        if (hits(e)) {
          ++e.frames_touched;
          for (int i = 0; i < e.spec.params.copies; ++i) out.push_back(current);
          mark_can(e, frame, false, "duplicated");
        }
        break;
      default: break;
    }
  }
  out.push_back(current);
}

void FaultEngine::can_injections(double t0_s, double t1_s, std::vector<FaultedFrame>& out) {
  for (auto& r : released_) out.push_back(r);
  released_.clear();
  if (active_count_ == 0) return;
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive) continue;
    const FaultKind k = e.spec.kind;
    if ((k != FaultKind::kInject && k != FaultKind::kFlood) || e.spec.params.frame.empty()) continue;
    const auto& p = e.spec.params;
    const can::CanFrame& f = p.can_frame;
    if (k == FaultKind::kInject && p.rate_hz <= 0.0) {
      if (!e.emitted_once) {
        out.push_back({f, t0_s, e.id, "injected"});
        ++e.frames_touched;
        e.emitted_once = true;
        if (!e.spec.duration_s) {
          deactivate(e, t0_s, "done");
          finish_or_rearm(e, t0_s);
        }
      }
      continue;
    }
    // From the count, not a running sum: no drift, exactly rate_hz frames per second, none at
    // or after the end of the fault's window.
    const double end_s = e.spec.duration_s ? std::min(t1_s, e.on_s + *e.spec.duration_s) : t1_s;
    for (double t = e.on_s + static_cast<double>(e.emitted) / p.rate_hz; t < end_s - 1e-9;
         t = e.on_s + static_cast<double>(++e.emitted) / p.rate_hz) {
      out.push_back({f, std::max(t, t0_s), e.id, "injected"});
      ++e.frames_touched;
    }
  }
}

}  // namespace lauv::bridge
