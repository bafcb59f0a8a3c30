// A compact latency histogram: log-linear buckets from 1 us to 10^4 s (10 per decade, plus
// under/overflow), fixed storage, no allocation when recording, so it can sit in the step path.
// The top reaches hours: a run that falls behind (a world at --speedup beyond what the CPU
// carries) is late by seconds to minutes, and those quantiles must still be read, not all
// answered with the maximum from one overflow bucket.
#pragma once

#include <array>
#include <cstdint>

namespace lauv::bridge {

class LatencyHistogram {
 public:
  void record(double seconds);
  std::uint64_t count() const { return count_; }
  double max_s() const { return max_s_; }
  double mean_s() const { return count_ ? sum_s_ / static_cast<double>(count_) : 0.0; }
  // Upper edge of the bucket holding the q-quantile (0 < q <= 1): within 26 % above the truth.
  double quantile_s(double q) const;

  // Read-only view of the buckets (for timing.json/csv). Bucket 0 holds everything below
  // 1 us (also negative and NaN), the last one everything from 10^4 s up.
  static constexpr int bucket_count() { return kBuckets; }
  static double bucket_lower_edge_s(int bucket);  // 0 for bucket 0
  static double bucket_upper_edge_s(int bucket);  // INFINITY for the last bucket
  std::uint64_t bucket_hits(int bucket) const;     // 0 for a bucket outside 0..bucket_count()-1

 private:
  static constexpr int kDecades = 10;         // 1e-6 .. 1e4 s
  static constexpr int kPerDecade = 10;
  static constexpr int kBuckets = kDecades * kPerDecade + 2;  // [0]: < 1 us, [last]: >= 1e4 s
  static int bucket_of(double seconds);
  static double upper_edge_s(int bucket);
  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  double sum_s_ = 0.0;
  double max_s_ = 0.0;
};

}  // namespace lauv::bridge
