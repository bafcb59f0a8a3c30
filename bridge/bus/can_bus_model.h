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
// Errors (ISO 11898-1 fault confinement): an error source (a fault) may make one transmission
// attempt of ours fail with a bit, stuff or CRC error. The bus then carries the frame up to
// the error, the error frame and the intermission (can::bits_before_error, error_frame_bits);
// the transmitter's TEC goes up 8, every other node's REC 1, and the frame contends again
// (automatic retransmission). A success lowers the transmitter's TEC by 1 and the receivers'
// REC by 1 (above 127: back to 127). TEC or REC above 127: error-passive (the transmitter
// suspends 8 bits after each of its frames' intermission); TEC above 255: bus-off, the node
// sends nothing until it has seen 128 sequences of 11 recessive bits (each frame's trailer is
// one, idle time one per 11 bits), then error-active with both counters 0 (a controller with
// automatic recovery). A node's queue may be bounded (add_node's max_queued: an emulated
// controller's mailboxes and its firmware's queue); a frame beyond it is refused and counted.
//
// Not modelled here: errors on outside frames (vcan carried them already); overload frames;
// error-warning (96) as a state of its own; bit timing inside a frame (synchronisation,
// sample points); a frame of ours that vcan already carried when an outside one overlaps it
// (counted, not moved).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "can_error_frame.h"
#include "can_frame.h"

namespace lauv::bridge {

enum class CanQueuePolicy : std::uint8_t { kPriority, kFifo };
enum class CanNodeState : std::uint8_t { kErrorActive, kErrorPassive, kBusOff };
const char* to_string(CanNodeState state);  // "error-active", "error-passive", "bus-off"

// One frame's way over the bus.
struct CanTransmission {
  can::CanFrame frame;
  int node = -1;             // -1: from outside
  std::uint64_t tag = 0;     // the caller's, handed back
  double t_release_s = 0.0;  // handed to its node's controller
  double t_start_s = 0.0;    // SOF: it won arbitration
  double t_eof_s = 0.0;      // end of EOF: the receivers have it (an error: the end of the error frame)
  int bits = 0;              // on the wire, with stuffing and intermission (an error: up to it, its frame, intermission)
  std::optional<can::BusErrorType> error;  // this attempt failed: the frame contends again
  int tec = 0, rec = 0;      // an error: the transmitter's counters after it
};

// A node's controller changing state, at t_s.
struct CanNodeEvent {
  double t_s = 0.0;
  int node = -1;
  CanNodeState from = CanNodeState::kErrorActive, to = CanNodeState::kErrorActive;
  int tec = 0, rec = 0;
};

struct CanNodeStatus {
  CanNodeState state = CanNodeState::kErrorActive;
  int tec = 0, rec = 0;
  std::uint64_t tx_errors = 0;         // its attempts that failed
  std::uint64_t bus_off_count = 0;
  std::uint64_t queue_full_drops = 0;  // frames its queue could not take
  std::size_t queued = 0;
};

// What the bus carried (a frame of ours counts when its EOF is handed out).
struct CanBusCounters {
  std::uint64_t frames = 0;           // of ours, carried
  std::uint64_t outside_frames = 0;
  std::uint64_t bits = 0;             // everything carried, ours and outside, with intermission
  std::uint64_t requeued_behind_outside = 0;  // placed frames of ours that an outside frame pushed back
  std::uint64_t outside_overlaps = 0;  // an outside frame over one of ours vcan carried already
  std::uint64_t error_frames = 0;      // failed attempts of ours
};

class CanBusModel {
 public:
  explicit CanBusModel(double bit_rate_bps);
  double bit_rate_bps() const { return bit_rate_bps_; }
  static constexpr std::size_t kUnbounded = std::numeric_limits<std::size_t>::max();
  // controller false: a source of frames with no controller of its own (injected, replayed):
  // its frames never fail and it counts no errors.
  int add_node(std::string name, CanQueuePolicy policy = CanQueuePolicy::kPriority, std::size_t max_queued = kUnbounded,
               bool controller = true);
  const std::string& node_name(int node) const { return nodes_.at(static_cast<std::size_t>(node)).name; }

  // A node's controller gets a frame at t_release_s (hand them in in time order per node).
  // False: its queue is full (counted), the frame is not sent.
  bool release(int node, const can::CanFrame& frame, double t_release_s, std::uint64_t tag = 0);
  // Asked once per transmission attempt as it wins arbitration: an error it fails with, if any.
  using ErrorSource = std::function<std::optional<can::BusErrorType>(const can::CanFrame&, int node, double t_start_s)>;
  void set_error_source(ErrorSource source) { error_source_ = std::move(source); }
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
  std::size_t node_count() const { return nodes_.size(); }
  CanNodeStatus node_status(int node) const;
  // The state changes since the last call, in time order.
  void take_events(std::vector<CanNodeEvent>& out);
  // Time the bus is busy with one frame (SOF to the end of its intermission), and SOF to the
  // end of its EOF (when its receivers have it).
  double frame_time_s(const can::CanFrame& frame) const;
  double eof_time_s(const can::CanFrame& frame) const;

 private:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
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
    std::size_t max_queued = kUnbounded;
    bool controller = true;
    std::deque<Waiting> fifo;                                     // kFifo: by release
    std::map<std::pair<std::uint64_t, std::uint64_t>, Waiting> by_key;  // kPriority: (key, seq)
    std::multiset<double> releases;  // of its waiting frames
    int tec = 0, rec = 0;
    CanNodeState state = CanNodeState::kErrorActive;
    double suspended_until_s = -kNever;  // error-passive: 8 bits after its own frame
    int recovery_sequences = 0;          // bus-off: 11-recessive-bit sequences seen
    double recovery_counted_until_s = 0.0;
    std::uint64_t tx_errors = 0, bus_off_count = 0, queue_full_drops = 0;
    std::size_t queued() const { return policy == CanQueuePolicy::kFifo ? fifo.size() : by_key.size(); }
  };
  // The node's frame that would contend at t_s (released by then), or nullptr.
  const Waiting* candidate(const Node& node, double t_s) const;
  void take(Node& node, const Waiting& w);
  void put_back(const CanTransmission& t);
  double earliest_release_s() const;
  double node_ready_s(const Node& node) const;  // when it can next contend (infinity: nothing to send)
  double recovery_s(const Node& node) const;    // bus-off: when it is back if the bus stays idle
  double next_arbitration_s() const;
  void on_bus_activity(double t_start_s, double t_free_s);  // counts recovery sequences of bus-off nodes
  void recover(Node& node, int index, double t_s);
  void set_state(Node& node, int index, double t_s);      // from its counters, with an event on a change
  void settle_success(int transmitter, double t_s);  // transmitter -1: an outside frame
  void settle_error(int transmitter, CanTransmission& t);
  double bus_free_after(const CanTransmission& t) const { return t.t_start_s + static_cast<double>(t.bits) / bit_rate_bps_; }

  double bit_rate_bps_;
  std::vector<Node> nodes_;
  ErrorSource error_source_;
  std::vector<CanNodeEvent> events_;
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
