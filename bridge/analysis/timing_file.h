// The bridge's own timing, read back from a run folder: timing.json (write_timing_files)
// or, for runs that predate it, the "timing" section of summary.json. Printed as a table
// or as one JSON document, like the capture report.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lauv::bridge::analysis {

struct TimingBucket {
  double lower_s = 0.0;
  std::optional<double> upper_s;  // none: unbounded (>= 1 s)
  std::uint64_t count = 0;
};

struct TimingMetric {
  std::string name;
  std::uint64_t count = 0;
  double mean_s = 0.0;
  double p50_s = 0.0;  // histogram quantiles: the bucket's upper edge (<= 26 % above the truth)
  double p99_s = 0.0;
  double p999_s = 0.0;
  double max_s = 0.0;
  std::vector<TimingBucket> buckets;  // empty for summary.json
};

struct TimingReport {
  std::string source;
  std::string format;  // "timing.json" or "summary.json"
  std::vector<TimingMetric> metrics;  // in file order
  nlohmann::ordered_json counters = nlohmann::ordered_json::object();
};

class TimingFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses either format (told apart by "metrics" vs "timing"); errors name the file and key.
TimingReport parse_timing_document(const std::string& text, const std::string& source_name);
TimingReport read_timing_file(const std::string& path);

nlohmann::ordered_json timing_report_json(const TimingReport& report);
std::string timing_report_table(const TimingReport& report);

}  // namespace lauv::bridge::analysis
