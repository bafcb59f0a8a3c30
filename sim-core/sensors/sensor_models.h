// Sensor models: vehicle truth -> what a real sensor would measure. The device twins ask
// for a sample when their firmware would take one, and encode it in the device's protocol.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "kinematics.h"
#include "noisy_channel.h"
#include "vehicle_params.h"
#include "vehicle_state.h"

namespace lauv::sim {

struct AhrsParams {
  Vector3 position_m = Vector3::Zero();  // sensor location relative to the CB, body frame
  NoiseParams euler_rad;
  NoiseParams angular_rate_rad_s;
  NoiseParams specific_force_m_s2;
  NoiseParams magnetic_field_T;
};

struct DepthSensorParams {
  Vector3 position_m = Vector3::Zero();
  NoiseParams pressure_Pa;
  NoiseParams temperature_degC;
};

struct GpsParams {
  Vector3 antenna_position_m = Vector3(0.0, 0.0, -0.1);  // above the hull
  double max_fix_depth_m = 0.0;   // antenna depth beyond which the signal is lost
  double reacquire_time_s = 3.0;  // time out of the water before the first fix
  NoiseParams horizontal_position_m;
  int satellites = 9;
  double hdop = 0.9;
};

struct SensorParams {
  AhrsParams ahrs;
  DepthSensorParams depth;
  GpsParams gps;
};

struct AhrsSample {
  EulerAngles euler;
  Vector3 angular_rate_rad_s;   // body frame
  Vector3 specific_force_m_s2;  // body frame: acceleration minus gravity (level at rest: z = -g)
  Vector3 magnetic_field_T;     // body frame
};

struct DepthSample {
  double pressure_Pa = 0.0;  // absolute
  double depth_m = 0.0;      // from the measured pressure, water density and gravity
  double temperature_degC = 0.0;
};

struct GpsSample {
  bool has_fix = false;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double speed_over_ground_m_s = 0.0;
  double course_over_ground_rad = 0.0;
  int satellites = 0;
  double hdop = 99.99;
};

// Water temperature at a depth, from the environment's surface value and gradient.
double water_temperature_degC(const EnvironmentParams& env, double depth_m);

// Flat-earth conversion from NED metres relative to the environment's origin.
void ned_to_geodetic(const EnvironmentParams& env, double north_m, double east_m, double& latitude_deg,
                     double& longitude_deg);

class AhrsModel {
 public:
  AhrsModel(const AhrsParams& params, const EnvironmentParams& env, std::uint64_t seed);
  AhrsSample sample(const VehicleState& truth, double dt_s);
  // Noise-free values at the sensor, for tests and logs.
  static Vector3 true_specific_force(const AhrsParams& params, const EnvironmentParams& env, const VehicleState& truth);

 private:
  AhrsParams params_;
  EnvironmentParams env_;
  std::array<NoisyChannel, 12> channels_;
};

class DepthSensorModel {
 public:
  DepthSensorModel(const DepthSensorParams& params, const EnvironmentParams& env, std::uint64_t seed);
  DepthSample sample(const VehicleState& truth, double dt_s);
  static double true_pressure_Pa(const DepthSensorParams& params, const EnvironmentParams& env, const VehicleState& truth);

 private:
  DepthSensorParams params_;
  EnvironmentParams env_;
  NoisyChannel pressure_;
  NoisyChannel temperature_;
};

class GpsModel {
 public:
  GpsModel(const GpsParams& params, const EnvironmentParams& env, std::uint64_t seed);
  // Call at the receiver's update rate; dt_s since the previous call.
  GpsSample sample(const VehicleState& truth, double dt_s);

 private:
  GpsParams params_;
  EnvironmentParams env_;
  NoisyChannel north_;
  NoisyChannel east_;
  double time_out_of_water_s_ = 0.0;
};

}  // namespace lauv::sim
