#include "analysis/period_statistics.h"

#include <algorithm>
#include <cmath>

namespace lauv::bridge::analysis {
namespace {
constexpr double kSecondsPerNs = 1e-9;
}

std::int64_t nearest_rank(std::span<const std::int64_t> sorted, double q) {
  if (sorted.empty()) return 0;
  const double n = static_cast<double>(sorted.size());
  // The small tolerance keeps e.g. 0.99 * 100 = 99.00000000000001 at rank 99.
  auto rank = static_cast<std::size_t>(std::ceil(q * n - 1e-9));
  rank = std::clamp<std::size_t>(rank, 1, sorted.size());
  return sorted[rank - 1];
}

std::vector<std::int64_t> periods_ns(std::span<const std::int64_t> times_ns) {
  std::vector<std::int64_t> periods;
  if (times_ns.size() < 2) return periods;
  periods.reserve(times_ns.size() - 1);
  for (std::size_t i = 1; i < times_ns.size(); ++i) periods.push_back(times_ns[i] - times_ns[i - 1]);
  return periods;
}

PeriodStatistics compute_period_statistics(std::span<const std::int64_t> times_ns, std::optional<std::int64_t> nominal_ns) {
  PeriodStatistics s;
  s.frames = times_ns.size();
  if (nominal_ns && *nominal_ns > 0) s.nominal_s = static_cast<double>(*nominal_ns) * kSecondsPerNs;
  std::vector<std::int64_t> periods = periods_ns(times_ns);
  s.periods = periods.size();
  if (periods.empty()) return s;

  const double count = static_cast<double>(periods.size());
  s.mean_s = static_cast<double>(times_ns.back() - times_ns.front()) / count * kSecondsPerNs;
  double sum_squares_s2 = 0.0;
  for (const std::int64_t p : periods) {
    const double deviation_s = static_cast<double>(p) * kSecondsPerNs - s.mean_s;
    sum_squares_s2 += deviation_s * deviation_s;
  }
  s.stddev_s = std::sqrt(sum_squares_s2 / count);

  if (s.nominal_s) {
    // Integer arithmetic: exact at the 1.5x / 0.5x thresholds.
    const std::int64_t nominal = *nominal_ns;
    for (const std::int64_t p : periods) {
      if (2 * p > 3 * nominal) {
        ++s.gaps;
        s.missing_frames += static_cast<std::uint64_t>((2 * p + nominal) / (2 * nominal) - 1);  // round half up
      } else if (2 * p < nominal) {
        ++s.bursts;
      }
    }
  }

  std::sort(periods.begin(), periods.end());
  auto seconds = [](std::int64_t ns) { return static_cast<double>(ns) * kSecondsPerNs; };
  s.min_s = seconds(periods.front());
  s.max_s = seconds(periods.back());
  s.p50_s = seconds(nearest_rank(periods, 0.5));
  s.p99_s = seconds(nearest_rank(periods, 0.99));
  s.p999_s = seconds(nearest_rank(periods, 0.999));
  return s;
}

}  // namespace lauv::bridge::analysis
