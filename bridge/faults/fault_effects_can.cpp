// CAN frames through the faults: in the order the faults were added, each active fault's
// effect may drop, hold, copy or alter a frame (kinds/), and the helpers they match with.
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

bool FaultEngine::on_can_link(const FaultTarget& t) const {
  return t.link.empty() || t.link == "can" || t.link == run_.can_interface;
}

bool FaultEngine::matches_can(const Entry& e, const can::CanFrame& frame, bool to_onboard) const {
  if (e.state != FaultState::kActive) return false;
  const auto& t = e.spec.target;
  if (!on_can_link(t)) return false;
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

bool FaultEngine::hits(Entry& e, double probability, int every_nth) {
  ++e.matched;
  if (every_nth > 0) return e.matched % static_cast<std::uint64_t>(every_nth) == 0;
  return probability >= 1.0 || e.random.uniform() < probability;
}

void FaultEngine::mark_can(const Entry& e, const can::CanFrame& frame, bool to_onboard, const char* action,
                           const can::CanFrame* original) {
  marks_.can(wall_now_s_, t_now_s_, run_.can_interface, frame, to_onboard, action, e.id, e.spec.name, original);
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
  CanPass pass{current, frame, extra, out};
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive) continue;
    if (e.effect->can_out(e, *this, pass) == FaultPass::kStop) return;
  }
  out.push_back(current);
  for (const auto& x : extra) out.push_back(x);
}

std::optional<can::BusErrorType> FaultEngine::can_bus_error(const can::CanFrame& frame, double t_s, double wall_s) {
  if (active_count_ == 0) return std::nullopt;
  t_now_s_ = t_s;
  wall_now_s_ = wall_s;
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive) continue;
    if (const auto error = e.effect->can_bus_error(e, *this, frame)) return error;
  }
  return std::nullopt;
}

void FaultEngine::can_in(const can::CanFrame& frame, double t_s, double wall_s, std::vector<FaultedFrame>& out) {
  t_now_s_ = t_s;
  wall_now_s_ = wall_s;
  FaultedFrame current{frame, t_s, 0, nullptr};
  if (active_count_ == 0) {
    out.push_back(current);
    return;
  }
  std::vector<FaultedFrame> extra;
  CanPass pass{current, frame, extra, out};
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive) continue;
    if (e.effect->can_in(e, *this, pass) == FaultPass::kStop) return;
  }
  out.push_back(current);
}

void FaultEngine::can_injections(double t0_s, double t1_s, std::vector<FaultedFrame>& out) {
  for (auto& r : released_) out.push_back(r);
  released_.clear();
  if (active_count_ == 0) return;
  for (auto& e : entries_)
    if (e.state == FaultState::kActive) e.effect->can_injections(e, *this, t0_s, t1_s, out);
}

}  // namespace lauv::bridge
