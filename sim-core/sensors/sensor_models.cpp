#include "sensor_models.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "angle_units.h"

namespace lauv::sim {

namespace {
constexpr double kEarthRadius_m = 6378137.0;  // WGS-84 equatorial; flat-earth is fine over a few km

std::array<NoisyChannel, 12> ahrs_channels(const AhrsParams& p, std::uint64_t seed) {
  auto ch = [&](const NoiseParams& n, const char* name) { return NoisyChannel(n, derive_seed(seed, name)); };
  return {ch(p.euler_rad, "ahrs.phi"),           ch(p.euler_rad, "ahrs.theta"),         ch(p.euler_rad, "ahrs.psi"),
          ch(p.angular_rate_rad_s, "ahrs.p"),     ch(p.angular_rate_rad_s, "ahrs.q"),     ch(p.angular_rate_rad_s, "ahrs.r"),
          ch(p.specific_force_m_s2, "ahrs.fx"),   ch(p.specific_force_m_s2, "ahrs.fy"),   ch(p.specific_force_m_s2, "ahrs.fz"),
          ch(p.magnetic_field_T, "ahrs.mx"),      ch(p.magnetic_field_T, "ahrs.my"),      ch(p.magnetic_field_T, "ahrs.mz")};
}

// Depth of a point fixed on the vehicle.
double point_depth_m(const VehicleState& truth, const Vector3& position_m) {
  return truth.position_ned_m.z() + truth.body_to_earth.row(2).dot(position_m);
}
}  // namespace

double water_temperature_degC(const EnvironmentParams& env, double depth_m) {
  return env.surface_temperature_degC + env.temperature_gradient_degC_per_m * std::max(0.0, depth_m);
}

void ned_to_geodetic(const EnvironmentParams& env, double north_m, double east_m, double& latitude_deg,
                     double& longitude_deg) {
  const double lat0_rad = env.origin_latitude_deg / kDegPerRad;
  latitude_deg = env.origin_latitude_deg + north_m / kEarthRadius_m * kDegPerRad;
  longitude_deg = env.origin_longitude_deg + east_m / (kEarthRadius_m * std::cos(lat0_rad)) * kDegPerRad;
}

AhrsModel::AhrsModel(const AhrsParams& params, const EnvironmentParams& env, std::uint64_t seed)
    : params_(params), env_(env), channels_(ahrs_channels(params, seed)) {}

Vector3 AhrsModel::true_specific_force(const AhrsParams& params, const EnvironmentParams& env, const VehicleState& truth) {
  const Vector3 nu1 = truth.nu.head<3>(), omega = truth.nu.tail<3>();
  const Vector3 nu1_dot = truth.nu_dot.head<3>(), omega_dot = truth.nu_dot.tail<3>();
  // Inertial acceleration of the sensor point in body axes (the current is constant).
  const Vector3 accel = nu1_dot + omega.cross(nu1) + omega_dot.cross(params.position_m) +
                        omega.cross(omega.cross(params.position_m));
  const Vector3 gravity_body = truth.body_to_earth.transpose() * Vector3(0.0, 0.0, env.gravity_m_s2);
  return accel - gravity_body;
}

AhrsSample AhrsModel::sample(const VehicleState& truth, double dt_s) {
  AhrsSample s;
  s.euler.phi_rad = wrap_angle_rad(channels_[0].sample(truth.euler.phi_rad, dt_s));
  s.euler.theta_rad = std::clamp(channels_[1].sample(truth.euler.theta_rad, dt_s), -std::numbers::pi / 2, std::numbers::pi / 2);
  s.euler.psi_rad = wrap_angle_rad(channels_[2].sample(truth.euler.psi_rad, dt_s));
  const Vector3 rate = truth.nu.tail<3>();
  const Vector3 force = true_specific_force(params_, env_, truth);
  const Vector3 field = truth.body_to_earth.transpose() * env_.magnetic_field_ned_T;
  for (int i = 0; i < 3; ++i) {
    s.angular_rate_rad_s(i) = channels_[3 + i].sample(rate(i), dt_s);
    s.specific_force_m_s2(i) = channels_[6 + i].sample(force(i), dt_s);
    s.magnetic_field_T(i) = channels_[9 + i].sample(field(i), dt_s);
  }
  return s;
}

DepthSensorModel::DepthSensorModel(const DepthSensorParams& params, const EnvironmentParams& env, std::uint64_t seed)
    : params_(params),
      env_(env),
      pressure_(params.pressure_Pa, derive_seed(seed, "depth.pressure")),
      temperature_(params.temperature_degC, derive_seed(seed, "depth.temperature")) {}

double DepthSensorModel::true_pressure_Pa(const DepthSensorParams& params, const EnvironmentParams& env,
                                          const VehicleState& truth) {
  const double depth_m = std::max(0.0, point_depth_m(truth, params.position_m));
  return env.atmospheric_pressure_Pa + env.water_density_kg_m3 * env.gravity_m_s2 * depth_m;
}

DepthSample DepthSensorModel::sample(const VehicleState& truth, double dt_s) {
  DepthSample s;
  s.pressure_Pa = pressure_.sample(true_pressure_Pa(params_, env_, truth), dt_s);
  s.depth_m = (s.pressure_Pa - env_.atmospheric_pressure_Pa) / (env_.water_density_kg_m3 * env_.gravity_m_s2);
  s.temperature_degC = temperature_.sample(water_temperature_degC(env_, point_depth_m(truth, params_.position_m)), dt_s);
  return s;
}

GpsModel::GpsModel(const GpsParams& params, const EnvironmentParams& env, std::uint64_t seed)
    : params_(params),
      env_(env),
      north_(params.horizontal_position_m, derive_seed(seed, "gps.north")),
      east_(params.horizontal_position_m, derive_seed(seed, "gps.east")) {}

GpsSample GpsModel::sample(const VehicleState& truth, double dt_s) {
  GpsSample s;
  const bool antenna_dry = point_depth_m(truth, params_.antenna_position_m) <= params_.max_fix_depth_m;
  time_out_of_water_s_ = antenna_dry ? time_out_of_water_s_ + dt_s : 0.0;
  // The noise channels advance on every call so the stream does not depend on dives.
  const Vector3 antenna_ned = truth.position_ned_m + truth.body_to_earth * params_.antenna_position_m;
  const double north_m = north_.sample(antenna_ned.x(), dt_s);
  const double east_m = east_.sample(antenna_ned.y(), dt_s);
  if (!antenna_dry || time_out_of_water_s_ < params_.reacquire_time_s) return s;
  s.has_fix = true;
  ned_to_geodetic(env_, north_m, east_m, s.latitude_deg, s.longitude_deg);
  const Vector3& v = truth.velocity_over_ground_ned_m_s;
  s.speed_over_ground_m_s = std::hypot(v.x(), v.y());
  s.course_over_ground_rad = std::atan2(v.y(), v.x());
  s.satellites = params_.satellites;
  s.hdop = params_.hdop;
  return s;
}

}  // namespace lauv::sim
