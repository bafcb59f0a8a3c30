#include "noisy_channel.h"

#include <cmath>

namespace lauv::sim {

double quantise(double value, double quantum) { return quantum > 0.0 ? std::round(value / quantum) * quantum : value; }

NoisyChannel::NoisyChannel(const NoiseParams& params, std::uint64_t seed) : params_(params), random_(seed) {}

double NoisyChannel::sample(double truth, double dt_s) {
  if (params_.random_walk_per_sqrt_s > 0.0 && dt_s > 0.0)
    walk_ += params_.random_walk_per_sqrt_s * std::sqrt(dt_s) * random_.normal();
  const double noise = params_.noise_std > 0.0 ? params_.noise_std * random_.normal() : 0.0;
  return quantise(truth + params_.bias + walk_ + noise, params_.quantum);
}

}  // namespace lauv::sim
