// The run's timing files: timing.json (summary statistics and the non-empty buckets of each
// latency histogram, plus the run's counters) and timing.csv (the buckets as rows), read back
// by `lauv-hil jitter RUN/timing.json`.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "timing/latency_histogram.h"

namespace lauv::bridge {

// timing.json: {"metrics": {NAME: {"unit": "s", "count", "mean_s", "p50_s", "p99_s", "p999_s",
// "max_s", "buckets": [{"lower_s", "upper_s", "count"}, ...]}}, "counters": counters}.
// Only non-empty buckets are listed; the overflow bucket (>= 1 s) has "upper_s": null.
// timing.csv: "metric,lower_s,upper_s,count", one row per non-empty bucket ("inf" upper edge).
// Throws std::runtime_error naming the file when it cannot be written; a null metric
// pointer or an empty or duplicate name is std::invalid_argument.
void write_timing_files(const std::string& folder,
                        const std::vector<std::pair<std::string, const LatencyHistogram*>>& metrics,
                        const nlohmann::ordered_json& counters);

// The JSON object of one metric as written to timing.json.
nlohmann::ordered_json timing_metric_json(const LatencyHistogram& histogram);

}  // namespace lauv::bridge
