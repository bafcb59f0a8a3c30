// One scalar measurement channel: truth + constant bias + random walk + white noise, then
// quantised to the sensor's resolution. Deterministic for a given seed.
#pragma once

#include <cstdint>

#include "random.h"

namespace lauv::sim {

struct NoiseParams {
  double noise_std = 0.0;               // white noise, standard deviation (unit of the value)
  double bias = 0.0;                    // constant offset
  double random_walk_per_sqrt_s = 0.0;  // bias instability: std grows with sqrt(time)
  double quantum = 0.0;                 // resolution; 0 = continuous
};

class NoisyChannel {
 public:
  NoisyChannel(const NoiseParams& params, std::uint64_t seed);
  // dt_s: time since the previous sample (drives the random walk).
  double sample(double truth, double dt_s);
  double walk() const { return walk_; }

 private:
  NoiseParams params_;
  Random random_;
  double walk_ = 0.0;
};

double quantise(double value, double quantum);

}  // namespace lauv::sim
