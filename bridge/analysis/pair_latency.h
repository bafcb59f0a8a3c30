// Request -> reply latency of paired messages (e.g. a ping request and its range reply).
// A request is answered by the first reply on the same interface after it (in time) and
// before the next request; a request followed by another request, or by the end of the
// capture, is unanswered. A reply with no pending request is counted as unsolicited.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analysis/capture.h"

namespace lauv::can {
class Database;
}

namespace lauv::bridge::analysis {

struct FrameSelector {
  std::uint32_t id = 0;
  bool extended = false;
  std::string label;  // as given, or the DBC name
  bool matches(const CaptureFrame& f) const { return f.id == id && f.extended == extended; }
};

struct PairSpec {
  FrameSelector request;
  FrameSelector reply;
};

// "REQ:REPLY": each a DBC message name (needs dbc) or a hex ID as candump writes it, with an
// optional 0x (8 digits or a value above 0x7FF: extended). Throws std::invalid_argument.
PairSpec parse_pair_spec(const std::string& text, const can::Database* dbc);
FrameSelector parse_frame_selector(const std::string& text, const can::Database* dbc);

struct PairLatency {
  PairSpec spec;
  std::uint64_t requests = 0;
  std::uint64_t answered = 0;
  std::uint64_t unanswered = 0;
  std::uint64_t unsolicited_replies = 0;
  double mean_s = 0.0;
  double p50_s = 0.0;  // nearest-rank, as for periods
  double p99_s = 0.0;
  double max_s = 0.0;
};

PairLatency compute_pair_latency(const Capture& capture, const std::vector<CaptureFrame>& frames_in_time_order,
                                 const PairSpec& spec);

}  // namespace lauv::bridge::analysis
