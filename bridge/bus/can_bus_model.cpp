#include "bus/can_bus_model.h"

#include <algorithm>
#include <stdexcept>

#include "frame_bits.h"

namespace lauv::bridge {

namespace {
constexpr int kRecessiveSequenceBits = 11;  // the bus-off recovery's unit
constexpr int kRecoverySequences = 128;
constexpr int kSuspendBits = 8;  // an error-passive transmitter's wait after its frame
}  // namespace

const char* to_string(CanNodeState state) {
  switch (state) {
    case CanNodeState::kErrorActive: return "error-active";
    case CanNodeState::kErrorPassive: return "error-passive";
    case CanNodeState::kBusOff: return "bus-off";
  }
  return "?";
}

CanBusModel::CanBusModel(double bit_rate_bps) : bit_rate_bps_(bit_rate_bps) {
  if (!(bit_rate_bps > 0.0)) throw std::invalid_argument("a CAN bus needs a bit rate above 0");
}

int CanBusModel::add_node(std::string name, CanQueuePolicy policy, std::size_t max_queued, bool controller) {
  Node node;
  node.name = std::move(name);
  node.policy = policy;
  node.max_queued = max_queued;
  node.controller = controller;
  nodes_.push_back(std::move(node));
  return static_cast<int>(nodes_.size() - 1);
}

double CanBusModel::frame_time_s(const can::CanFrame& frame) const {
  return static_cast<double>(can::wire_bits(frame).total_bits) / bit_rate_bps_;
}

double CanBusModel::eof_time_s(const can::CanFrame& frame) const {
  return static_cast<double>(can::wire_bits(frame).total_bits - can::kIntermissionBits) / bit_rate_bps_;
}

bool CanBusModel::release(int node, const can::CanFrame& frame, double t_release_s, std::uint64_t tag) {
  Node& n = nodes_.at(static_cast<std::size_t>(node));
  if (n.queued() >= n.max_queued) {
    ++n.queue_full_drops;
    return false;
  }
  Waiting w{frame, can::arbitration_key(frame), next_seq_++, t_release_s, tag};
  if (n.policy == CanQueuePolicy::kFifo) {
    n.fifo.push_back(w);
  } else {
    n.by_key.emplace(std::make_pair(w.key, w.seq), w);
  }
  n.releases.insert(t_release_s);
  ++waiting_count_;
  return true;
}

const CanBusModel::Waiting* CanBusModel::candidate(const Node& node, double t_s) const {
  if (node.state == CanNodeState::kBusOff || node.suspended_until_s > t_s) return nullptr;
  if (node.policy == CanQueuePolicy::kFifo) {
    // The oldest frame is the only one its mailbox offers, whatever waits behind it.
    return !node.fifo.empty() && node.fifo.front().t_release_s <= t_s ? &node.fifo.front() : nullptr;
  }
  for (const auto& [key, w] : node.by_key)
    if (w.t_release_s <= t_s) return &w;  // the lowest key released by then
  return nullptr;
}

void CanBusModel::take(Node& node, const Waiting& w) {
  node.releases.erase(node.releases.find(w.t_release_s));
  --waiting_count_;
  if (node.policy == CanQueuePolicy::kFifo) {
    node.fifo.pop_front();
  } else {
    node.by_key.erase(std::make_pair(w.key, w.seq));
  }
}

void CanBusModel::put_back(const CanTransmission& t) {
  Node& n = nodes_.at(static_cast<std::size_t>(t.node));
  Waiting w{t.frame, can::arbitration_key(t.frame), next_seq_++, t.t_release_s, t.tag};
  if (n.policy == CanQueuePolicy::kFifo) {
    n.fifo.push_front(w);  // (put back latest first: the order stays)
  } else {
    n.by_key.emplace(std::make_pair(w.key, w.seq), w);
  }
  n.releases.insert(t.t_release_s);
  ++waiting_count_;
}

double CanBusModel::earliest_release_s() const {
  double t = kNever;
  for (const auto& n : nodes_)
    if (!n.releases.empty()) t = std::min(t, *n.releases.begin());
  return t;
}

double CanBusModel::recovery_s(const Node& node) const {
  return node.recovery_counted_until_s +
         static_cast<double>((kRecoverySequences - node.recovery_sequences) * kRecessiveSequenceBits) / bit_rate_bps_;
}

double CanBusModel::node_ready_s(const Node& node) const {
  if (node.releases.empty()) return kNever;
  double t = std::max(*node.releases.begin(), node.suspended_until_s);
  if (node.state == CanNodeState::kBusOff) t = std::max(t, recovery_s(node));
  return t;
}

CanNodeStatus CanBusModel::node_status(int node) const {
  const Node& n = nodes_.at(static_cast<std::size_t>(node));
  return CanNodeStatus{n.state, n.tec, n.rec, n.tx_errors, n.bus_off_count, n.queue_full_drops, n.queued()};
}

void CanBusModel::take_events(std::vector<CanNodeEvent>& out) {
  out.insert(out.end(), events_.begin(), events_.end());
  events_.clear();
}

void CanBusModel::set_state(Node& node, int index, double t_s) {
  const CanNodeState from = node.state;
  CanNodeState to = CanNodeState::kErrorActive;
  if (node.tec > 255) {
    to = CanNodeState::kBusOff;
  } else if (node.tec > 127 || node.rec > 127) {
    to = CanNodeState::kErrorPassive;
  }
  if (from == CanNodeState::kBusOff && to != CanNodeState::kBusOff) return;  // only recovery ends it
  if (to == from) return;
  node.state = to;
  if (to == CanNodeState::kBusOff) {
    ++node.bus_off_count;
    node.recovery_sequences = 0;
    node.recovery_counted_until_s = t_s;
  }
  events_.push_back(CanNodeEvent{t_s, index, from, to, node.tec, node.rec});
}

void CanBusModel::recover(Node& node, int index, double t_s) {
  node.tec = 0;
  node.rec = 0;
  node.state = CanNodeState::kErrorActive;
  node.suspended_until_s = t_s;  // not before it is back, however long the bus has been free
  events_.push_back(CanNodeEvent{t_s, index, CanNodeState::kBusOff, CanNodeState::kErrorActive, 0, 0});
}

void CanBusModel::on_bus_activity(double t_start_s, double t_free_s) {
  for (auto& n : nodes_) {
    if (n.state != CanNodeState::kBusOff || t_free_s <= n.recovery_counted_until_s) continue;
    // The idle time before the frame, in whole sequences, then the frame's recessive tail.
    const double gap_bits = std::max(0.0, (t_start_s - n.recovery_counted_until_s) * bit_rate_bps_);
    const int in_gap = static_cast<int>(gap_bits / kRecessiveSequenceBits + 1e-9);
    // Back within the idle time: left as it is, recovery_s() is that moment (advance() says so).
    if (in_gap >= kRecoverySequences - n.recovery_sequences) continue;
    n.recovery_sequences += in_gap + 1;
    n.recovery_counted_until_s = t_free_s;
  }
}

void CanBusModel::settle_success(int transmitter, double t_s) {
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    Node& n = nodes_[i];
    if (!n.controller) continue;
    if (static_cast<int>(i) == transmitter) {
      if (n.tec > 0) --n.tec;
    } else if (n.state != CanNodeState::kBusOff) {
      n.rec = n.rec > 127 ? 127 : std::max(0, n.rec - 1);
    }
    set_state(n, static_cast<int>(i), t_s);
  }
}

void CanBusModel::settle_error(int transmitter, CanTransmission& t) {
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    Node& n = nodes_[i];
    if (!n.controller) continue;
    if (static_cast<int>(i) == transmitter) {
      n.tec += 8;
      ++n.tx_errors;
    } else if (n.state != CanNodeState::kBusOff) {
      ++n.rec;
    }
    set_state(n, static_cast<int>(i), t.t_eof_s);
  }
  const Node& tx = nodes_[static_cast<std::size_t>(transmitter)];
  t.tec = tx.tec;
  t.rec = tx.rec;
}

double CanBusModel::after_outside(double t_s) const {
  for (const auto& [start_s, free_s] : outside_busy_)
    if (start_s <= t_s && t_s < free_s) t_s = free_s;  // (by start: back-to-back ones in turn)
  return t_s;
}

double CanBusModel::next_arbitration_s() const {
  if (waiting_count_ == 0) return kNever;
  double ready_s = kNever;
  for (const auto& n : nodes_) ready_s = std::min(ready_s, node_ready_s(n));
  if (ready_s == kNever) return kNever;
  return after_outside(std::max(bus_free_s_, ready_s));
}

double CanBusModel::next_deadline_s() const {
  double t = placed_.empty() ? kNever : placed_.front().t_eof_s;
  for (const auto& n : nodes_)
    if (n.state == CanNodeState::kBusOff) t = std::min(t, recovery_s(n));
  return std::min(t, next_arbitration_s());
}

void CanBusModel::advance(double t_s, double t_known_s, std::vector<CanTransmission>& out) {
  for (;;) {
    while (!placed_.empty() && placed_.front().t_eof_s <= t_s) {
      // Counted as the bus carried it: a frame placed but not yet at its EOF when the run
      // stops was never on vcan.
      const CanTransmission& done = placed_.front();
      handed_free_s_ = std::max(handed_free_s_, bus_free_after(done));
      if (done.error) {
        ++counters_.error_frames;
      } else {
        ++counters_.frames;
      }
      counters_.bits += static_cast<std::uint64_t>(done.bits);
      out.push_back(done);
      placed_.pop_front();
    }
    const double start_s = next_arbitration_s();
    // A bus-off node that has seen its 128 sequences before anything else can start is back.
    int recovering = -1;
    double recovered_at_s = kNever;
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      if (nodes_[i].state == CanNodeState::kBusOff && recovery_s(nodes_[i]) < recovered_at_s) {
        recovered_at_s = recovery_s(nodes_[i]);
        recovering = static_cast<int>(i);
      }
    if (recovering >= 0 && recovered_at_s <= start_s && recovered_at_s < t_known_s) {
      recover(nodes_[static_cast<std::size_t>(recovering)], recovering, recovered_at_s);
      continue;
    }
    if (!(start_s < t_known_s)) return;  // nothing waits, or a release before it may still come
    // Arbitration: each node offers one frame; the lowest key wins.
    int winner = -1;
    const Waiting* best = nullptr;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      const Waiting* c = candidate(nodes_[i], start_s);
      if (c != nullptr && (best == nullptr || c->key < best->key)) {
        best = c;
        winner = static_cast<int>(i);
      }
    }
    if (best == nullptr) return;  // (cannot be: start_s is when some node is ready)
    CanTransmission t;
    t.frame = best->frame;
    t.node = winner;
    t.tag = best->tag;
    t.t_release_s = best->t_release_s;
    t.t_start_s = start_s;
    Node& tx = nodes_[static_cast<std::size_t>(winner)];
    take(tx, *best);
    if (error_source_ && tx.controller) t.error = error_source_(t.frame, winner, start_s);
    if (t.error) {
      // Up to the error, the error frame, the intermission; the frame contends again.
      const bool crc = *t.error == can::BusErrorType::kCrc;
      const int before = can::bits_before_error(t.frame, crc);
      t.bits = before + can::error_frame_bits(crc) + can::kIntermissionBits;
      t.t_eof_s = start_s + static_cast<double>(before + can::error_frame_bits(crc)) / bit_rate_bps_;
      put_back(t);
    } else {
      t.bits = can::wire_bits(t.frame).total_bits;
      t.t_eof_s = start_s + static_cast<double>(t.bits - can::kIntermissionBits) / bit_rate_bps_;
    }
    bus_free_s_ = bus_free_after(t);
    on_bus_activity(start_s, bus_free_s_);
    if (t.error) {
      settle_error(winner, t);
    } else {
      settle_success(winner, t.t_eof_s);
    }
    if (tx.state == CanNodeState::kErrorPassive) tx.suspended_until_s = bus_free_s_ + static_cast<double>(kSuspendBits) / bit_rate_bps_;
    for (const auto& [outside_start_s, outside_free_s] : outside_busy_)
      if (start_s < outside_start_s && outside_start_s < bus_free_s_) ++counters_.outside_overlaps;  // ours won it: vcan has both
    placed_.push_back(t);
  }
}

void CanBusModel::outside_frame(const can::CanFrame& frame, double t_eof_s) {
  const int bits = can::wire_bits(frame).total_bits;
  const double start_s = t_eof_s - static_cast<double>(bits - can::kIntermissionBits) / bit_rate_bps_;
  const double free_s = t_eof_s + static_cast<double>(can::kIntermissionBits) / bit_rate_bps_;
  ++counters_.outside_frames;
  counters_.bits += static_cast<std::uint64_t>(bits);
  if (start_s < handed_free_s_) ++counters_.outside_overlaps;  // vcan carried one of ours in its time
  // Ours placed to start after it began lost that arbitration: they wait behind it. (A failed
  // attempt's frame is queued again already; the counters it moved stay moved.)
  while (!placed_.empty() && placed_.back().t_start_s >= start_s) {
    if (!placed_.back().error) put_back(placed_.back());
    placed_.pop_back();
    ++counters_.requeued_behind_outside;
  }
  on_bus_activity(start_s, free_s);
  settle_success(-1, t_eof_s);  // every node of ours received it
  bus_free_s_ = placed_.empty() ? handed_free_s_ : bus_free_after(placed_.back());
  const auto at = std::upper_bound(outside_busy_.begin(), outside_busy_.end(), std::make_pair(start_s, free_s));
  outside_busy_.insert(at, {start_s, free_s});
  // Those that end before anything of ours could still start no longer matter.
  while (!outside_busy_.empty() && outside_busy_.front().second <= std::min(bus_free_s_, earliest_release_s()))
    outside_busy_.pop_front();
}

}  // namespace lauv::bridge
