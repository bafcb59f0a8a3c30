// One classical CAN bus in virtual time, as the wire would carry it: each emulated node hands
// its frames to its own controller (a transmit queue: lowest ID first, or first in first out
// as MCUs with FIFO mailboxes do); when the bus falls idle the lowest arbitration key among the
// nodes' candidates wins and occupies the bus for its exact length (can::wire_bits): its
// receivers have it at the end of its EOF, and the next frame may start after the 3-bit
// intermission. A frame from outside (the on-board computer on vcan, which cannot be delayed)
// is taken to have won the bus and held it up to its stamp: no frame of ours starts inside
// that time, and ours placed to start in it wait behind it. Pure: no socket, no clock; times
// are the caller's virtual seconds.
//
// Not modelled here: error frames and retransmissions, the error counters (issue 23's later
// part); bit timing inside a frame (synchronisation, sample points); a frame of ours that
// vcan already carried when an outside one overlaps it (counted, not moved).
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "can_frame.h"

namespace lauv::bridge {

enum class CanQueuePolicy : std::uint8_t { kPriority, kFifo };

// One frame's way over the bus.
struct CanTransmission {
  can::CanFrame frame;
  int node = -1;             // -1: from outside
  std::uint64_t tag = 0;     // the caller's, handed back
  double t_release_s = 0.0;  // handed to its node's controller
  double t_start_s = 0.0;    // SOF: it won arbitration
  double t_eof_s = 0.0;      // end of EOF: the receivers have it
  int bits = 0;              // on the wire, with stuffing and intermission
};

struct CanBusCounters {
  std::uint64_t frames = 0;           // of ours, carried
  std::uint64_t outside_frames = 0;
  std::uint64_t bits = 0;             // everything carried, ours and outside, with intermission
  std::uint64_t requeued_behind_outside = 0;  // placed frames of ours that an outside frame pushed back
  std::uint64_t outside_overlaps = 0;  // an outside frame over one of ours vcan carried already
};

class CanBusModel {
 public:
  explicit CanBusModel(double bit_rate_bps);
  double bit_rate_bps() const { return bit_rate_bps_; }
  int add_node(std::string name, CanQueuePolicy policy = CanQueuePolicy::kPriority);
  const std::string& node_name(int node) const { return nodes_.at(static_cast<std::size_t>(node)).name; }

  // A node's controller gets a frame at t_release_s (hand them in in time order per node).
  void release(int node, const can::CanFrame& frame, double t_release_s, std::uint64_t tag = 0);
  // A frame from outside whose EOF ended at t_eof_s (its receive stamp).
  void outside_frame(const can::CanFrame& frame, double t_eof_s);

  // Places every frame whose arbitration comes before t_known_s (every release before then has
  // been handed in, so none can still win it) and appends, in bus order, those whose EOF is at
  // or before t_s.
  void advance(double t_s, double t_known_s, std::vector<CanTransmission>& out);
  // When advance next has something to do: the next placed frame's EOF, or the next
  // arbitration (infinity: nothing waits).
  double next_deadline_s() const;

  std::size_t waiting() const { return waiting_count_; }
  const CanBusCounters& counters() const { return counters_; }
  // Time the bus is busy with one frame (SOF to the end of its intermission), and SOF to the
  // end of its EOF (when its receivers have it).
  double frame_time_s(const can::CanFrame& frame) const;
  double eof_time_s(const can::CanFrame& frame) const;

 private:
  struct Waiting {
    can::CanFrame frame;
    std::uint64_t key = 0;
    std::uint64_t seq = 0;
    double t_release_s = 0.0;
    std::uint64_t tag = 0;
  };
  struct Node {
    std::string name;
    CanQueuePolicy policy;
    std::deque<Waiting> fifo;                                     // kFifo: by release
    std::map<std::pair<std::uint64_t, std::uint64_t>, Waiting> by_key;  // kPriority: (key, seq)
  };
  // The node's frame that would contend at t_s (released by then), or nullptr.
  const Waiting* candidate(const Node& node, double t_s) const;
  void take(Node& node, const Waiting& w);
  void put_back(const CanTransmission& t);
  double earliest_release_s() const { return releases_.empty() ? kNever : *releases_.begin(); }
  double next_arbitration_s() const;
  double bus_free_after(const CanTransmission& t) const { return t.t_start_s + static_cast<double>(t.bits) / bit_rate_bps_; }

  static constexpr double kNever = std::numeric_limits<double>::infinity();
  double bit_rate_bps_;
  std::vector<Node> nodes_;
  std::multiset<double> releases_;  // of every waiting frame
  std::size_t waiting_count_ = 0;
  std::uint64_t next_seq_ = 0;
  std::deque<CanTransmission> placed_;  // won arbitration, EOF not yet handed out
  // Outside frames' time on the bus, [SOF, end of intermission), by start: no frame of ours
  // starts inside one. (Kept as intervals, not as the bus's end: a frame of ours released
  // before one, but handed in after it, as after a late wake, still goes first.)
  std::deque<std::pair<double, double>> outside_busy_;
  double after_outside(double t_s) const;
  double bus_free_s_ = -kNever;         // the end of the last intermission placed
  double handed_free_s_ = -kNever;      // the end of the last intermission handed out (vcan carried it)
  CanBusCounters counters_;
};

}  // namespace lauv::bridge
