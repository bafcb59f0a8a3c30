// The whole jitter analysis of one capture: per-message period statistics (per interface),
// bus load and request -> reply latencies. The report is what the table, the JSON and the
// plots print.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/bus_load.h"
#include "analysis/capture.h"
#include "analysis/pair_latency.h"
#include "analysis/period_statistics.h"

namespace lauv::can {
class Database;
}

namespace lauv::bridge::analysis {

struct MessageReport {
  std::string interface;
  std::uint32_t id = 0;
  bool extended = false;
  std::string name;                   // from the DBC; empty when unknown or no DBC
  PeriodStatistics periods;
  std::vector<std::int64_t> times_ns;  // the message's timestamps in time order (plots)
};

struct CaptureReport {
  std::string source;
  std::string format;  // the capture's: candump, pcap, pcapng
  std::uint64_t lines = 0;
  std::uint64_t other_packets = 0;  // pcap: error frames, packets of other link types
  std::uint64_t frames = 0;
  std::uint64_t bad_lines = 0;
  std::vector<std::string> bad_line_examples;
  double first_s = 0.0;  // epoch seconds of the first and last frame
  double last_s = 0.0;
  double duration_s = 0.0;
  std::uint32_t bitrate_bit_s = 0;
  std::string dbc_source;              // empty without a DBC
  std::vector<MessageReport> messages;  // sorted by interface, then extended, then ID
  std::vector<BusLoad> bus_loads;       // one per interface
  std::vector<PairLatency> pairs;
};

struct AnalysisOptions {
  std::uint32_t bitrate_bit_s = 500000;
  std::vector<PairSpec> pairs;
};

// dbc may be null (no names, no nominal cycle times, so no gaps or bursts).
CaptureReport analyze_capture(Capture capture, const can::Database* dbc, const AnalysisOptions& options);

}  // namespace lauv::bridge::analysis
