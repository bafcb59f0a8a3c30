#include "sensor_twins.h"

#include <cmath>

namespace lauv::shim {
namespace {
constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
}  // namespace

AhrsTwin::AhrsTwin(const can::Database& dbc, const SensorDeviceParams& params, const sim::AhrsParams& sensor,
                   const sim::EnvironmentParams& env, std::uint64_t seed, EventSink* events)
    : CanDeviceTwin("ahrs", "AHRS", dbc, params.common, seed, events),
      model_(sensor, env, sim::derive_seed(seed, "ahrs.model")),
      euler_(dbc.message("AHRS_Euler")),
      rates_(dbc.message("AHRS_Rates")),
      accel_(dbc.message("AHRS_Accel")),
      mag_(dbc.message("AHRS_MagField")) {
  for (const auto* m : {&euler_, &rates_, &accel_, &mag_}) add_periodic(m->name);
}

const sim::AhrsSample& AhrsTwin::sample_at(double t_s, const sim::VehicleState& truth) {
  // One measurement cycle feeds the Euler, rate and acceleration frames of the same instant.
  if (std::abs(t_s - sample_time_s_) > 1e-3) {
    sample_ = model_.sample(truth, sample_time_s_ < 0 ? 0.0 : t_s - sample_time_s_);
    sample_time_s_ = t_s;
  }
  return sample_;
}

void AhrsTwin::fill_periodic(const Periodic& p, double t_send_s, const DeviceWorld& world, can::CanFrame& frame) {
  const sim::AhrsSample& s = sample_at(t_send_s, world.truth);
  auto* d = frame.data.data();
  const can::MessageDef& m = *p.message;
  if (&m == &euler_) {
    can::encode(m.signal("Roll"), s.euler.phi_rad, d);
    can::encode(m.signal("Pitch"), s.euler.theta_rad, d);
    can::encode(m.signal("Yaw"), s.euler.psi_rad, d);
    report_measurement(t_send_s, "roll_deg", s.euler.phi_rad * kDegPerRad);
    report_measurement(t_send_s, "pitch_deg", s.euler.theta_rad * kDegPerRad);
    report_measurement(t_send_s, "heading_deg", s.euler.psi_rad * kDegPerRad);
  } else if (&m == &rates_) {
    can::encode(m.signal("RollRate"), s.angular_rate_rad_s.x(), d);
    can::encode(m.signal("PitchRate"), s.angular_rate_rad_s.y(), d);
    can::encode(m.signal("YawRate"), s.angular_rate_rad_s.z(), d);
  } else if (&m == &accel_) {
    can::encode(m.signal("AccelX"), s.specific_force_m_s2.x(), d);
    can::encode(m.signal("AccelY"), s.specific_force_m_s2.y(), d);
    can::encode(m.signal("AccelZ"), s.specific_force_m_s2.z(), d);
  } else if (&m == &mag_) {
    can::encode(m.signal("MagX"), s.magnetic_field_T.x(), d);
    can::encode(m.signal("MagY"), s.magnetic_field_T.y(), d);
    can::encode(m.signal("MagZ"), s.magnetic_field_T.z(), d);
  }
}

DepthSensorTwin::DepthSensorTwin(const can::Database& dbc, const SensorDeviceParams& params,
                                 const sim::DepthSensorParams& sensor, const sim::EnvironmentParams& env,
                                 std::uint64_t seed, EventSink* events)
    : CanDeviceTwin("depth_sensor", "DEPTH", dbc, params.common, seed, events),
      model_(sensor, env, sim::derive_seed(seed, "depth.model")),
      data_(dbc.message("DEPTH_Data")) {
  add_periodic(data_.name);
}

void DepthSensorTwin::fill_periodic(const Periodic&, double t_send_s, const DeviceWorld& world, can::CanFrame& frame) {
  const sim::DepthSample s = model_.sample(world.truth, t_send_s - last_sample_s_);
  last_sample_s_ = t_send_s;
  auto* d = frame.data.data();
  can::encode(data_.signal("Pressure"), s.pressure_Pa, d);
  can::encode(data_.signal("Temperature"), s.temperature_degC, d);
  can::encode(data_.signal("Depth"), s.depth_m, d);
  report_measurement(t_send_s, "depth_m", s.depth_m);
}

GpsTwin::GpsTwin(const can::Database& dbc, const SensorDeviceParams& params, const sim::GpsParams& sensor,
                 const sim::EnvironmentParams& env, std::uint64_t seed, EventSink* events)
    : CanDeviceTwin("gps", "GPS", dbc, params.common, seed, events),
      model_(sensor, env, sim::derive_seed(seed, "gps.model")),
      latitude_(dbc.message("GPS_FixLatitude")),
      longitude_(dbc.message("GPS_FixLongitude")) {
  add_periodic(latitude_.name);
  add_periodic(longitude_.name);
}

void GpsTwin::fill_periodic(const Periodic& p, double t_send_s, const DeviceWorld& world, can::CanFrame& frame) {
  auto* d = frame.data.data();
  if (p.message == &latitude_) {
    // One receiver solution per second feeds both frames.
    fix_ = model_.sample(world.truth, t_send_s - last_sample_s_);
    last_sample_s_ = t_send_s;
    if (fix_.has_fix != had_fix_) log_event(t_send_s, fix_.has_fix ? "gps_fix" : "gps_fix_lost", "");
    had_fix_ = fix_.has_fix;
    can::encode(latitude_.signal("Latitude"), fix_.has_fix ? fix_.latitude_deg : 0.0, d);
    can::encode(latitude_.signal("FixType"), fix_.has_fix ? 3 : 0, d);
    can::encode(latitude_.signal("Satellites"), fix_.has_fix ? fix_.satellites : 0, d);
  } else {
    can::encode(longitude_.signal("Longitude"), fix_.has_fix ? fix_.longitude_deg : 0.0, d);
    can::encode(longitude_.signal("Hdop"), fix_.hdop, d);
  }
}

}  // namespace lauv::shim
