#include "vehicle_feed.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "angle_units.h"
#include "logging/log_text.h"

namespace lauv::bridge {
namespace {

constexpr std::size_t kRecentEvents = 50;
// Samples kept: the history and one more, so the oldest still reaches 60 s back.
constexpr std::size_t kMaxSamples = static_cast<std::size_t>(VehicleFeed::kHistory_s / VehicleFeed::kSamplePeriod_s) + 1;

double rounded(double value, double step) { return std::round(value / step) * step + 0.0; }  // + 0.0: no "-0"

// A compass reads [0, 360).
double compass_deg(double angle_rad) { return std::fmod(std::fmod(angle_rad * sim::kDegPerRad, 360.0) + 360.0, 360.0); }

nlohmann::ordered_json degrees(const std::vector<double>& angles_deg) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (double a : angles_deg) list.push_back(rounded(a, 0.01));
  return list;
}

}  // namespace

void IdPeriods::add(double wall_s) {
  ++frames;
  if (last_wall_s >= 0.0 && wall_s >= last_wall_s) {
    periods_s[next] = wall_s - last_wall_s;
    next = (next + 1) % kWindow;
    count = std::min(count + 1, kWindow);
  }
  last_wall_s = wall_s;
}

nlohmann::ordered_json IdPeriods::json(std::uint32_t id, const std::string& name) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < count; ++i) sum += periods_s[i];
  const double mean = count > 0 ? sum / static_cast<double>(count) : 0.0;
  // The histogram is centred on the median: one long gap (a pause, a bus-off) moves the mean
  // far from every other period, not the median.
  std::vector<double> sorted(periods_s.begin(), periods_s.begin() + static_cast<std::ptrdiff_t>(count));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(count / 2), sorted.end());
  const double median = count > 0 ? sorted[count / 2] : 0.0;
  double square_sum = 0.0;
  std::vector<std::uint64_t> hist(kBins, 0);
  constexpr double bin_s = 2.0 * kHalfRange_s / kBins;
  for (std::size_t i = 0; i < count; ++i) {
    square_sum += (periods_s[i] - mean) * (periods_s[i] - mean);
    const double deviation = periods_s[i] - median;
    const int bin = static_cast<int>(std::floor((deviation + kHalfRange_s) / bin_s));
    ++hist[static_cast<std::size_t>(std::clamp(bin, 0, kBins - 1))];  // outside the range: the end bins
  }
  nlohmann::ordered_json edges = nlohmann::ordered_json::array();
  for (int i = 0; i <= kBins; ++i) edges.push_back(-kHalfRange_s + i * bin_s);
  return {{"id", fmt::format("0x{:03X}", id)},
          {"name", name},
          {"frames", frames},
          {"period_mean_s", mean},
          {"period_median_s", median},
          {"period_stddev_s", count > 1 ? std::sqrt(square_sum / static_cast<double>(count - 1)) : 0.0},
          {"hist_edges_s", edges},
          {"hist", hist}};
}

VehicleFeed::VehicleFeed(const can::Database* dbc) : dbc_(dbc) {}

void VehicleFeed::after_step(double t_s, const sim::VehicleState& truth, const sim::ActuatorState& actuators,
                             const sim::ActuatorSetpoints& setpoints) {
  if (t_s + 1e-9 < next_sample_s_) return;
  next_sample_s_ = (std::floor(t_s / kSamplePeriod_s + 1e-6) + 1.0) * kSamplePeriod_s;
  Sample s;
  s.t_s = rounded(t_s, 1e-3);
  const auto fresh = [&](const Reading& r) { return t_s - r.t_s <= kReportedFresh_s ? r.value : std::nullopt; };
  s.reported_depth_m = fresh(reported_depth_m_);
  s.reported_roll_deg = fresh(reported_roll_deg_);
  s.reported_pitch_deg = fresh(reported_pitch_deg_);
  s.reported_heading_deg = fresh(reported_heading_deg_);
  s.depth_m = truth.depth_m();
  s.roll_deg = truth.euler.phi_rad * sim::kDegPerRad;
  s.pitch_deg = truth.euler.theta_rad * sim::kDegPerRad;
  s.heading_deg = compass_deg(truth.euler.psi_rad);
  s.north_m = truth.position_ned_m.x();
  s.east_m = truth.position_ned_m.y();
  s.u_m_s = truth.nu(0);
  s.rpm = actuators.propeller_rpm;
  s.rpm_set = setpoints.propeller_rpm;
  for (double a : actuators.fin_angles_rad) s.fins_deg.push_back(a * sim::kDegPerRad);
  for (std::size_t i = 0; i < actuators.fin_angles_rad.size(); ++i)
    s.fins_set_deg.push_back(i < setpoints.fin_angles_rad.size() ? setpoints.fin_angles_rad[i] * sim::kDegPerRad : 0.0);
  samples_.push_back(std::move(s));
  ++samples_taken_;
  if (samples_.size() > kMaxSamples) samples_.pop_front();
}

void VehicleFeed::can_frame(double wall_time_s, const can::CanFrame& frame, bool received, double) {
  if (received || frame.error || frame.remote) return;  // the bridge's own frames only
  periods_[frame.id | (frame.extended ? 0x8000'0000u : 0u)].add(wall_time_s);
}

void VehicleFeed::measured(double t_s, const std::string&, const char* quantity, double value) {
  const std::string_view q(quantity);
  if (q == "depth_m") reported_depth_m_ = {value, t_s};
  else if (q == "roll_deg") reported_roll_deg_ = {value, t_s};
  else if (q == "pitch_deg") reported_pitch_deg_ = {value, t_s};
  else if (q == "heading_deg") reported_heading_deg_ = {compass_deg(value / sim::kDegPerRad), t_s};
}

void VehicleFeed::skip_to_now() {
  samples_sent_ = samples_taken_;
  new_events_.clear();
}

void VehicleFeed::event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) {
  EventLine line{t_s, log_text(device), log_text(kind), log_text(detail)};
  recent_events_.push_back(line);
  if (recent_events_.size() > kRecentEvents) recent_events_.pop_front();
  if (new_events_.size() >= kMaxEventsPerUpdate) {
    ++events_skipped_;  // a burst between two updates: the log has them all
    return;
  }
  new_events_.push_back(std::move(line));
}

nlohmann::ordered_json VehicleFeed::sample_json(const Sample& s) {
  nlohmann::ordered_json j{{"t", s.t_s},
                           {"depth_m", rounded(s.depth_m, 1e-4)},
                           {"roll_deg", rounded(s.roll_deg, 1e-3)},
                           {"pitch_deg", rounded(s.pitch_deg, 1e-3)},
                           {"heading_deg", rounded(s.heading_deg, 1e-3)},
                           {"north_m", rounded(s.north_m, 1e-3)},
                           {"east_m", rounded(s.east_m, 1e-3)},
                           {"u_m_s", rounded(s.u_m_s, 1e-4)},
                           {"rpm", rounded(s.rpm, 0.1)},
                           {"rpm_set", rounded(s.rpm_set, 0.1)},
                           {"fins_deg", degrees(s.fins_deg)},
                           {"fins_set_deg", degrees(s.fins_set_deg)}};
  nlohmann::ordered_json reported = nlohmann::ordered_json::object();
  if (s.reported_depth_m) reported["depth_m"] = rounded(*s.reported_depth_m, 1e-4);
  if (s.reported_roll_deg) reported["roll_deg"] = rounded(*s.reported_roll_deg, 1e-3);
  if (s.reported_pitch_deg) reported["pitch_deg"] = rounded(*s.reported_pitch_deg, 1e-3);
  if (s.reported_heading_deg) reported["heading_deg"] = rounded(*s.reported_heading_deg, 1e-3);
  j["reported"] = std::move(reported);
  return j;
}

nlohmann::ordered_json VehicleFeed::event_json(const EventLine& e) {
  nlohmann::ordered_json j{{"t_s", e.t_s}, {"device", e.device}, {"kind", e.kind}};
  if (!e.detail.empty()) j["detail"] = e.detail;
  return j;
}

nlohmann::ordered_json VehicleFeed::all_samples() const {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Sample& s : samples_) list.push_back(sample_json(s));
  return list;
}

nlohmann::ordered_json VehicleFeed::take_new_samples() {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  // Those still held: a page that read slowly misses what fell out of the history.
  const std::uint64_t first_held = samples_taken_ - samples_.size();
  for (std::uint64_t i = std::max(samples_sent_, first_held); i < samples_taken_; ++i)
    list.push_back(sample_json(samples_[static_cast<std::size_t>(i - first_held)]));
  samples_sent_ = samples_taken_;
  return list;
}

nlohmann::ordered_json VehicleFeed::take_new_events() {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const EventLine& e : new_events_) list.push_back(event_json(e));
  new_events_.clear();
  return list;
}

nlohmann::ordered_json VehicleFeed::recent_events() const {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const EventLine& e : recent_events_) list.push_back(event_json(e));
  return list;
}

nlohmann::ordered_json VehicleFeed::id_periods_json() const {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& [key, periods] : periods_) {
    const bool extended = (key & 0x8000'0000u) != 0;
    const std::uint32_t id = key & 0x7FFF'FFFFu;
    const can::MessageDef* m = dbc_ != nullptr ? dbc_->find_message(id, extended) : nullptr;
    list.push_back(periods.json(id, m != nullptr ? m->name : ""));
  }
  return list;
}

}  // namespace lauv::bridge
