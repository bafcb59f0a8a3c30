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
    const double range_m = (beacon.position_ned_m - world.truth.position_ned_m).norm();
    if (range_m > params_.max_range_m) continue;
    if (random().uniform() < params_.dropout_probability) {
      log_event(t_s, "lbl_dropout", fmt::format("beacon {}", beacon.id));
      continue;
    }
    double travel_s = 2.0 * range_m / world.environment.sound_speed_m_s + params_.turnaround_s +
                      params_.timing_noise_s * random().normal();
    int quality = 100;
    if (random().uniform() < params_.outlier_probability) {
      travel_s += params_.outlier_extra_s;
      quality = 60;
      log_event(t_s, "lbl_outlier", fmt::format("beacon {}", beacon.id));
    }
    pending_.push(t_s + travel_s, {beacon.id, travel_s, quality});
  }
}

double LblModemTwin::own_deadline_s() const { return pending_.next_time_s(); }

// A reply due before t_until_s goes out at its time, or at t_s when that came later (the
// truth of the step it was computed in).
void LblModemTwin::on_due(double t_s, double t_until_s, const DeviceWorld&, TwinOutput& out) {
  pending_.pop_before(t_until_s, [&](double t_reply_s, const PendingReply& reply) {
    can::CanFrame frame = can::make_frame(range_);
    can::encode(range_.signal("BeaconId"), reply.beacon_id, frame.data.data());
    can::encode(range_.signal("TravelTime"), reply.travel_time_s, frame.data.data());
    can::encode(range_.signal("Quality"), reply.quality_percent, frame.data.data());
    send_event_frame(range_, frame, std::max(t_s, t_reply_s), out);
  });
}

}  // namespace lauv::shim
