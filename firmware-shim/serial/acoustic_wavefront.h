// Where a sound wavefront meets a moving receiver: a spherical front leaves a fixed point at a
// known time and spreads at the speed of sound; the receiver moves in a straight line between
// two sampled positions (the start and end of one physics step). Pure geometry, no clock.
#pragma once

#include <optional>

#include "kinematics.h"

namespace lauv::shim {

// A position known at two times, moving at constant velocity in between.
struct LinearTrack {
  double t0_s = 0.0;
  double t1_s = 0.0;
  sim::Vector3 p0_ned_m = sim::Vector3::Zero();
  sim::Vector3 p1_ned_m = sim::Vector3::Zero();

  sim::Vector3 at(double t_s) const;
};

// The time in [t_from_s, t_until_s] at which the front that left source_ned_m at t_emit_s reaches
// the receiver: c (t - t_emit) = |receiver(t) - source|. t_from_s when the front is already
// there; nullopt when it is still short of the receiver at t_until_s (or the interval is empty).
// A receiver slower than sound is met once; the root is bracketed and found to ~1e-12 s.
std::optional<double> wavefront_arrival_s(const sim::Vector3& source_ned_m, double t_emit_s, double sound_speed_m_s,
                                          const LinearTrack& receiver, double t_from_s, double t_until_s);

}  // namespace lauv::shim
