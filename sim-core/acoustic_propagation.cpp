#include "acoustic_propagation.h"

#include <algorithm>

namespace lauv::sim {

void BeaconRoundTrip::propagate(double t_end_s, const Vector3& transducer_ned_m, double sound_speed_m_s, double max_range_m) {
  if (lost || arrived) return;
  const double c = std::max(1.0, sound_speed_m_s);
  if (!launched) {
    if (t_query_s >= t_end_s) return;
    const double outbound_m = (beacon_ned_m - transducer_ned_m).norm();
    if (outbound_m > max_range_m) {
      lost = true;
      return;
    }
    t_bounce_s = t_query_s + outbound_m / c + turnaround_s;
    launched = true;
  }
  if (t_bounce_s >= t_end_s) return;
  // The reply's wavefront reaches wherever the vehicle is now.
  const double t = t_bounce_s + (beacon_ned_m - transducer_ned_m).norm() / c + extra_delay_s;
  if (t < t_end_s) {
    arrived = true;
    t_arrival_s = t;
  }
}

Vector3 LinearTrack::at(double t_s) const {
  const double span_s = t1_s - t0_s;
  if (span_s <= 0.0) return p1_ned_m;
  const double u = std::clamp((t_s - t0_s) / span_s, 0.0, 1.0);
  return p0_ned_m + u * (p1_ned_m - p0_ned_m);
}

std::optional<double> wavefront_arrival_s(const Vector3& source_ned_m, double t_emit_s, double sound_speed_m_s,
                                          const LinearTrack& receiver, double t_from_s, double t_until_s) {
  t_from_s = std::max(t_from_s, t_emit_s);  // no front before it is emitted
  if (t_from_s > t_until_s) return std::nullopt;
  // Positive once the front has passed the receiver; increasing while the receiver is subsonic.
  const auto ahead_m = [&](double t_s) {
    return sound_speed_m_s * (t_s - t_emit_s) - (receiver.at(t_s) - source_ned_m).norm();
  };
  if (ahead_m(t_from_s) >= 0.0) return t_from_s;
  if (ahead_m(t_until_s) < 0.0) return std::nullopt;
  double lo = t_from_s, hi = t_until_s;
  for (int i = 0; i < 200 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;  // the doubles between them are exhausted
    (ahead_m(mid) < 0.0 ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace lauv::sim
