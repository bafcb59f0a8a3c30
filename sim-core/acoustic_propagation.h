// Sound in the water between a vehicle's transducer and what it talks to, on the virtual
// clock: the one acoustic model of every twin that pings (the CAN LBL modem and the serial
// Micro-Modem alike). Pure geometry and timing, no clock, no random numbers (a twin draws a
// reply's fate itself and hands it in).
//
// A transponder (an LBL beacon) is fixed; the vehicle moves. A query leaves the transducer,
// reaches the beacon after the outbound distance at the speed of sound, waits the beacon's
// turnaround, and its reply reaches the vehicle wherever it has moved to since: both legs are
// sampled at the physics steps (the transducer's position of the step the front is followed
// in). Between vehicles, both move: a front spreads from a point at a known time and meets a
// receiver moving in a straight line between two step samples (wavefront_arrival_s).
#pragma once

#include <optional>

#include "kinematics.h"

namespace lauv::sim {

// One query of a fixed transponder, followed step by step until its reply arrives.
struct BeaconRoundTrip {
  Vector3 beacon_ned_m = Vector3::Zero();
  double t_query_s = 0.0;     // the query leaves the transducer
  double turnaround_s = 0.0;  // the beacon's real reply delay
  double extra_delay_s = 0.0;  // multipath: a longer route, really later
  bool lost = false;           // dropped, or the beacon out of reach
  bool launched = false;       // the outbound leg is known
  double t_bounce_s = 0.0;     // the beacon starts replying
  bool arrived = false;
  double t_arrival_s = 0.0;    // the reply's front at the transducer

  // Follows the fronts over a step ending at t_end_s, with the transducer where the step's
  // truth has it: the outbound leg once the query has left (lost beyond max_range_m), the
  // reply once the beacon has sent it. Does nothing once lost or arrived.
  void propagate(double t_end_s, const Vector3& transducer_ned_m, double sound_speed_m_s, double max_range_m);
  // Not needed before this time (the query's departure, then the bounce); every step after.
  double next_needed_s() const { return launched ? t_bounce_s : t_query_s; }
  bool in_flight() const { return !lost && !arrived; }
};

// A position known at two times, moving at constant velocity in between.
struct LinearTrack {
  double t0_s = 0.0;
  double t1_s = 0.0;
  Vector3 p0_ned_m = Vector3::Zero();
  Vector3 p1_ned_m = Vector3::Zero();

  Vector3 at(double t_s) const;
};

// The time in [t_from_s, t_until_s] at which the front that left source_ned_m at t_emit_s reaches
// the receiver: c (t - t_emit) = |receiver(t) - source|. t_from_s when the front is already
// there; nullopt when it is still short of the receiver at t_until_s (or the interval is empty).
// A receiver slower than sound is met once; the root is bracketed and found to ~1e-12 s.
std::optional<double> wavefront_arrival_s(const Vector3& source_ned_m, double t_emit_s, double sound_speed_m_s,
                                          const LinearTrack& receiver, double t_from_s, double t_until_s);

}  // namespace lauv::sim
