// Statistics of the periods between consecutive frames of one message, against its nominal
// cycle time when it has one.
//
// Definitions (stated here once, used by the table, the JSON and the tests):
//  - period: difference of consecutive timestamps after sorting by time (n frames, n-1 periods);
//  - mean: arithmetic mean of the periods (= (last - first) / (n - 1));
//  - stddev: population standard deviation of the periods (divides by n-1 periods, i.e. by
//    their count, not by count - 1);
//  - pQ: nearest-rank order statistic: the k-th smallest period, k = ceil(Q * count), k >= 1;
//  - gap: a period > 1.5 x nominal; it stands for round(period / nominal) - 1 missing frames
//    (rounded half up);
//  - burst: a period < 0.5 x nominal.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace lauv::bridge::analysis {

struct PeriodStatistics {
  std::uint64_t frames = 0;
  std::uint64_t periods = 0;  // frames - 1 (0 for fewer than 2 frames; then every value below is 0)
  double mean_s = 0.0;
  double stddev_s = 0.0;
  double min_s = 0.0;
  double max_s = 0.0;
  double p50_s = 0.0;
  double p99_s = 0.0;
  double p999_s = 0.0;
  std::optional<double> nominal_s;  // the DBC cycle time; without it no gaps/bursts are judged
  std::uint64_t gaps = 0;
  std::uint64_t missing_frames = 0;
  std::uint64_t bursts = 0;
};

// The nearest-rank q-quantile (0 < q <= 1) of sorted values; 0 for none.
std::int64_t nearest_rank(std::span<const std::int64_t> sorted, double q);

// times_ns: the message's timestamps in time order. nominal_ns: its cycle time (> 0) if periodic.
PeriodStatistics compute_period_statistics(std::span<const std::int64_t> times_ns, std::optional<std::int64_t> nominal_ns);

// The periods themselves (consecutive differences), for plots.
std::vector<std::int64_t> periods_ns(std::span<const std::int64_t> times_ns);

}  // namespace lauv::bridge::analysis
