// Latency samples summarised the way `lauv-hil jitter` does it: nearest-rank order
// statistics (the k-th smallest, k = ceil(q n)), exact to the nanosecond.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace lauv::rt_probe {

class SampleStats {
 public:
  void add_s(double seconds) { samples_ns_.push_back(static_cast<std::int64_t>(seconds * 1e9 + (seconds < 0 ? -0.5 : 0.5))); }
  std::size_t count() const { return samples_ns_.size(); }
  // {"count", "min_s", "mean_s", "p50_s", "p99_s", "p999_s", "max_s"}; quantiles null when empty.
  nlohmann::ordered_json summary() const;

 private:
  std::vector<std::int64_t> samples_ns_;
};

}  // namespace lauv::rt_probe
