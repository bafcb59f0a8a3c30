#pragma once
// Degrees are for people (configs, status, logs); the model and the twins compute in radians.

#include <numbers>

namespace lauv::sim {
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
}  // namespace lauv::sim
