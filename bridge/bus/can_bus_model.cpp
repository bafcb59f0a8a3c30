#include "bus/can_bus_model.h"

#include <algorithm>
#include <stdexcept>

#include "frame_bits.h"

namespace lauv::bridge {

CanBusModel::CanBusModel(double bit_rate_bps) : bit_rate_bps_(bit_rate_bps) {
  if (!(bit_rate_bps > 0.0)) throw std::invalid_argument("a CAN bus needs a bit rate above 0");
}

int CanBusModel::add_node(std::string name, CanQueuePolicy policy) {
  nodes_.push_back(Node{std::move(name), policy, {}, {}});
  return static_cast<int>(nodes_.size() - 1);
}

double CanBusModel::frame_time_s(const can::CanFrame& frame) const {
  return static_cast<double>(can::wire_bits(frame).total_bits) / bit_rate_bps_;
}

double CanBusModel::eof_time_s(const can::CanFrame& frame) const {
  return static_cast<double>(can::wire_bits(frame).total_bits - can::kIntermissionBits) / bit_rate_bps_;
}

void CanBusModel::release(int node, const can::CanFrame& frame, double t_release_s, std::uint64_t tag) {
  Node& n = nodes_.at(static_cast<std::size_t>(node));
  Waiting w{frame, can::arbitration_key(frame), next_seq_++, t_release_s, tag};
  if (n.policy == CanQueuePolicy::kFifo) {
    n.fifo.push_back(w);
  } else {
    n.by_key.emplace(std::make_pair(w.key, w.seq), w);
  }
  releases_.insert(t_release_s);
  ++waiting_count_;
}

const CanBusModel::Waiting* CanBusModel::candidate(const Node& node, double t_s) const {
  if (node.policy == CanQueuePolicy::kFifo) {
    // The oldest frame is the only one its mailbox offers, whatever waits behind it.
    return !node.fifo.empty() && node.fifo.front().t_release_s <= t_s ? &node.fifo.front() : nullptr;
  }
  for (const auto& [key, w] : node.by_key)
    if (w.t_release_s <= t_s) return &w;  // the lowest key released by then
  return nullptr;
}

void CanBusModel::take(Node& node, const Waiting& w) {
  releases_.erase(releases_.find(w.t_release_s));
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
  releases_.insert(t.t_release_s);
  ++waiting_count_;
}

double CanBusModel::after_outside(double t_s) const {
  for (const auto& [start_s, free_s] : outside_busy_)
    if (start_s <= t_s && t_s < free_s) t_s = free_s;  // (by start: back-to-back ones in turn)
  return t_s;
}

double CanBusModel::next_arbitration_s() const {
  if (waiting_count_ == 0) return kNever;
  return after_outside(std::max(bus_free_s_, earliest_release_s()));
}

double CanBusModel::next_deadline_s() const {
  const double eof_s = placed_.empty() ? kNever : placed_.front().t_eof_s;
  return std::min(eof_s, next_arbitration_s());
}

void CanBusModel::advance(double t_s, double t_known_s, std::vector<CanTransmission>& out) {
  for (;;) {
    while (!placed_.empty() && placed_.front().t_eof_s <= t_s) {
      handed_free_s_ = std::max(handed_free_s_, bus_free_after(placed_.front()));
      out.push_back(placed_.front());
      placed_.pop_front();
    }
    const double start_s = next_arbitration_s();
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
    if (best == nullptr) return;  // (cannot be: start_s is at or after the earliest release)
    CanTransmission t;
    t.frame = best->frame;
    t.node = winner;
    t.tag = best->tag;
    t.t_release_s = best->t_release_s;
    t.t_start_s = start_s;
    t.bits = can::wire_bits(best->frame).total_bits;
    t.t_eof_s = start_s + static_cast<double>(t.bits - can::kIntermissionBits) / bit_rate_bps_;
    take(nodes_[static_cast<std::size_t>(winner)], *best);
    bus_free_s_ = bus_free_after(t);
    for (const auto& [outside_start_s, outside_free_s] : outside_busy_)
      if (start_s < outside_start_s && outside_start_s < bus_free_s_) ++counters_.outside_overlaps;  // ours won it: vcan has both
    ++counters_.frames;
    counters_.bits += static_cast<std::uint64_t>(t.bits);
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
  // Ours placed to start after it began lost that arbitration: they wait behind it.
  while (!placed_.empty() && placed_.back().t_start_s >= start_s) {
    put_back(placed_.back());
    --counters_.frames;
    counters_.bits -= static_cast<std::uint64_t>(placed_.back().bits);
    placed_.pop_back();
    ++counters_.requeued_behind_outside;
  }
  bus_free_s_ = placed_.empty() ? handed_free_s_ : bus_free_after(placed_.back());
  const auto at = std::upper_bound(outside_busy_.begin(), outside_busy_.end(), std::make_pair(start_s, free_s));
  outside_busy_.insert(at, {start_s, free_s});
  // Those that end before anything of ours could still start no longer matter.
  while (!outside_busy_.empty() && outside_busy_.front().second <= std::min(bus_free_s_, earliest_release_s()))
    outside_busy_.pop_front();
}

}  // namespace lauv::bridge
