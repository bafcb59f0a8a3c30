#include "latency_histogram.h"

#include <algorithm>
#include <cmath>

namespace lauv::bridge {
namespace {
constexpr double kTop_s = 1e4;  // 1e-6 s x 10^kDecades: the overflow bucket's lower edge
}  // namespace

int LatencyHistogram::bucket_of(double seconds) {
  if (!(seconds >= 1e-6)) return 0;  // also negative and NaN
  if (seconds >= kTop_s) return kBuckets - 1;
  const double decades = std::log10(seconds / 1e-6);  // 0 .. kDecades
  return 1 + std::min(kDecades * kPerDecade - 1, static_cast<int>(decades * kPerDecade));
}

double LatencyHistogram::upper_edge_s(int bucket) {
  if (bucket <= 0) return 1e-6;
  if (bucket >= kBuckets - 1) return INFINITY;
  return 1e-6 * std::pow(10.0, static_cast<double>(bucket) / kPerDecade);
}

double LatencyHistogram::bucket_lower_edge_s(int bucket) { return bucket <= 0 ? 0.0 : upper_edge_s(bucket - 1); }

double LatencyHistogram::bucket_upper_edge_s(int bucket) { return upper_edge_s(bucket); }

std::uint64_t LatencyHistogram::bucket_hits(int bucket) const {
  if (bucket < 0 || bucket >= kBuckets) return 0;
  return buckets_[static_cast<size_t>(bucket)];
}

void LatencyHistogram::record(double seconds) {
  ++buckets_[static_cast<size_t>(bucket_of(seconds))];
  ++count_;
  sum_s_ += seconds;
  max_s_ = std::max(max_s_, seconds);
}

double LatencyHistogram::quantile_s(double q) const {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += buckets_[static_cast<size_t>(b)];
    if (seen >= rank) return std::min(upper_edge_s(b), max_s_);
  }
  return max_s_;
}

}  // namespace lauv::bridge
