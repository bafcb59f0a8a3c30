// Restbus replay (`lauv-hil replay`): the recorded frames of some DBC transmitters, taken from
// a capture, each at its recorded time relative to the capture's first frame (virtual time 0
// is the run's start), optionally over and over (--loop). Pure: no clock, no I/O; the CAN bus
// runtime asks it what is due and sends it.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/capture.h"
#include "can_frame.h"
#include "dbc.h"

namespace lauv::bridge {

// Names or a capture that cannot be replayed: the message says which and why.
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReplayRequest {
  std::vector<std::string> nodes;  // DBC transmitters (BO_ ... NODE), e.g. MCU, SCU
  bool loop = false;
  std::string log_interface;  // the capture's interface to take; empty: its only one
  std::uint32_t bus_bitrate_bit_s = 500000;  // the DBC's BS_: frames closer than it carries are moved apart
};

// What the capture held besides the replayed frames (every frame is in exactly one count).
struct ReplaySkipped {
  std::uint64_t other_nodes = 0;      // DBC messages of nodes not named
  std::uint64_t unknown_id = 0;       // IDs the DBC does not define
  std::uint64_t remote = 0;           // remote requests (sent by whoever asks, not by the node)
  std::uint64_t other_interface = 0;  // frames of the capture's other interfaces
  std::uint64_t bad_lines = 0;        // malformed lines the capture skipped (--skip-bad)
  std::map<std::string, std::uint64_t> by_node;  // other_nodes per transmitter
};

class ReplaySchedule {
 public:
  struct Entry {
    double t_s;  // since the capture's first frame
    can::CanFrame frame;
  };

  // Throws ReplayError: a node the DBC does not transmit from (naming those it has), OBC (the
  // on-board software's own node is what the HIL tests: it runs live), no frame of the named
  // nodes, several interfaces and none chosen, --loop with fewer than two frames. The capture
  // must have been read with keep_payloads.
  ReplaySchedule(const analysis::Capture& capture, const can::Database& dbc, const ReplayRequest& request);

  // The next frame's virtual time (infinity when a single pass is over), and the frame.
  double next_time_s() const;
  const can::CanFrame& next_frame() const { return entries_[cursor_].frame; }
  void pop();  // the next frame was taken

  const std::vector<std::string>& nodes() const { return nodes_; }
  const std::vector<Entry>& entries() const { return entries_; }
  const ReplaySkipped& skipped() const { return skipped_; }
  const std::string& interface() const { return interface_; }
  const std::string& source() const { return source_; }
  bool loop() const { return loop_; }
  // One pass: the capture's span plus its mean frame interval, so that the next pass's first
  // frame follows the last one as the frames followed each other.
  double pass_length_s() const { return pass_length_s_; }
  std::uint64_t passes_started() const { return pass_ + 1; }
  // Frames of a pass moved later so that each starts after the one before it has left the bus
  // (a frame's worst-case bits at the bus's bitrate): a log with denser stamps than the bus can
  // carry (merged, rewritten, or from a faster bus) is paced to the bus, --loop included.
  std::uint64_t paced_to_bus() const { return paced_to_bus_; }
  std::uint64_t taken() const { return taken_; }

 private:
  std::string source_;
  std::string interface_;
  std::vector<std::string> nodes_;
  std::vector<Entry> entries_;  // in time order (log order among equal times)
  ReplaySkipped skipped_;
  bool loop_ = false;
  double pass_length_s_ = 0.0;
  std::uint64_t paced_to_bus_ = 0;
  std::size_t cursor_ = 0;
  std::uint64_t pass_ = 0;
  std::uint64_t taken_ = 0;
};

// "MCU,SCU" and repeated options into node names (empty ones refused, duplicates dropped).
std::vector<std::string> split_node_list(const std::vector<std::string>& texts);

}  // namespace lauv::bridge
