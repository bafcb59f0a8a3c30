#include "timing/step_timing_recorder.h"

namespace lauv::bridge {

std::vector<std::pair<std::string, const LatencyHistogram*>> StepTimingRecorder::metrics() const {
  return {{"step_lateness", &step_lateness_},
          {"step_compute", &step_compute_},
          {"command_to_step", &command_to_step_},
          {"frame_send_lateness", &frame_send_lateness_},
          {"serial_send_lateness", &serial_send_lateness_}};
}

nlohmann::ordered_json StepTimingRecorder::counters_json() const {
  nlohmann::ordered_json per_wake = nlohmann::ordered_json::object();
  for (int n = 1; n <= kMaxRunLength; ++n) {
    const std::uint64_t hits = wakes_with_steps(n);
    if (hits == 0) continue;
    per_wake[n == kMaxRunLength ? std::to_string(n) + "+" : std::to_string(n)] = hits;
  }
  return {{"step_period_s", static_cast<double>(step_period_ns_) * 1e-9},
          {"steps", steps_},
          {"overruns", overruns_},
          {"missed_deadlines", missed_deadlines_},
          {"wakes", wakes_},
          {"wakes_without_step", wakes_without_step_},
          {"catch_up_wakes", catch_up_wakes_},
          {"longest_catch_up", longest_catch_up_},
          {"steps_per_wake", std::move(per_wake)}};
}

nlohmann::ordered_json StepTimingRecorder::stats_json(const LatencyHistogram& h) {
  return {{"count", h.count()},          {"mean_s", h.mean_s()},           {"p50_s", h.quantile_s(0.5)},
          {"p99_s", h.quantile_s(0.99)}, {"p999_s", h.quantile_s(0.999)}, {"max_s", h.max_s()}};
}

}  // namespace lauv::bridge
