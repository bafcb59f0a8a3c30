#include "lbl_modem_twin.h"

#include <algorithm>

#include <fmt/format.h>

namespace lauv::shim {

LblModemTwin::LblModemTwin(const can::Database& dbc, const LblModemParams& params, std::uint64_t seed, EventSink* events)
    : CanDeviceTwin("lbl_modem", "LBL", dbc, params.common, seed, events),
      params_(params),
      request_(dbc.message("OBC_LblPingReq")),
      range_(dbc.message("LBL_Range")) {}

void LblModemTwin::on_command(const can::MessageDef& m, const can::CanFrame& frame, double t_s, const DeviceWorld& world) {
  if (&m != &request_) return;
  const auto mask = static_cast<unsigned>(can::decode(m.signal("BeaconMask"), frame.data.data()));
  for (const auto& beacon : world.environment.lbl_beacons) {
    if (beacon.id < 0 || beacon.id > 7 || !(mask & (1u << beacon.id))) continue;
    if ((beacon.position_ned_m - world.truth.position_ned_m).norm() > params_.max_range_m) continue;
    if (random().uniform() < params_.dropout_probability) {
      log_event(t_s, "lbl_dropout", fmt::format("beacon {}", beacon.id));
      continue;
    }
    RangeQuery q;
    q.beacon_ned_m = beacon.position_ned_m;
    q.t_query_s = t_s;
    q.turnaround_s = params_.turnaround_s;
    q.beacon_id = beacon.id;
    q.detection_jitter_s = params_.timing_noise_s * random().normal();
    if (random().uniform() < params_.outlier_probability) {
      q.extra_delay_s = params_.outlier_extra_s;
      q.quality_percent = 60;
      log_event(t_s, "lbl_outlier", fmt::format("beacon {}", beacon.id));
    }
    in_flight_.push_back(q);
  }
}

double LblModemTwin::own_deadline_s() const {
  double t = kNoDeadline_s;
  for (const auto& q : in_flight_) t = std::min(t, q.next_needed_s());
  return t;
}

// The fronts followed over the step with the truth of its start; a reply that arrived goes
// out at its measured arrival, or at t_s when that came before (a beacon a few metres off).
void LblModemTwin::on_due(double t_s, double t_until_s, const DeviceWorld& world, TwinOutput& out) {
  for (auto& q : in_flight_) {
    q.propagate(t_until_s, world.truth.position_ned_m, world.environment.sound_speed_m_s, params_.max_range_m);
    if (!q.arrived) continue;
    const double travel_s = q.t_arrival_s - q.t_query_s + q.detection_jitter_s;
    can::CanFrame frame = can::make_frame(range_);
    can::encode(range_.signal("BeaconId"), q.beacon_id, frame.data.data());
    can::encode(range_.signal("TravelTime"), travel_s, frame.data.data());
    can::encode(range_.signal("Quality"), q.quality_percent, frame.data.data());
    send_event_frame(range_, frame, std::max(t_s, q.t_query_s + travel_s), out);
  }
  std::erase_if(in_flight_, [](const RangeQuery& q) { return !q.in_flight(); });
}

}  // namespace lauv::shim
