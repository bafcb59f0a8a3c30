#include "sample_stats.h"

#include <algorithm>
#include <numeric>

#include "analysis/period_statistics.h"

namespace lauv::rt_probe {

nlohmann::ordered_json SampleStats::summary() const {
  nlohmann::ordered_json j;
  j["count"] = samples_ns_.size();
  std::vector<std::int64_t> sorted = samples_ns_;
  std::sort(sorted.begin(), sorted.end());
  const auto s = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-9; };
  if (sorted.empty()) {
    for (const char* k : {"min_s", "mean_s", "p50_s", "p99_s", "p999_s", "max_s"}) j[k] = nullptr;
    return j;
  }
  const double sum_ns = std::accumulate(sorted.begin(), sorted.end(), 0.0,
                                        [](double acc, std::int64_t v) { return acc + static_cast<double>(v); });
  j["min_s"] = s(sorted.front());
  j["mean_s"] = sum_ns * 1e-9 / static_cast<double>(sorted.size());
  j["p50_s"] = s(bridge::analysis::nearest_rank(sorted, 0.50));
  j["p99_s"] = s(bridge::analysis::nearest_rank(sorted, 0.99));
  j["p999_s"] = s(bridge::analysis::nearest_rank(sorted, 0.999));
  j["max_s"] = s(sorted.back());
  return j;
}

}  // namespace lauv::rt_probe
