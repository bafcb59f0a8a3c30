#include "sensor_models.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "vehicle_fixture.h"

namespace lauv::sim {
namespace {

VehicleState level_at(double depth_m) {
  VehicleState s;
  s.position_ned_m = Vector3(10.0, -5.0, depth_m);
  return s;
}

TEST(NoisyChannel, SameSeedSameSamplesOtherSeedOtherSamples) {
  const NoiseParams n{0.1, 0.0, 0.01, 0.0};
  NoisyChannel a(n, 42), b(n, 42), c(n, 43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.sample(1.0, 0.02);
    EXPECT_DOUBLE_EQ(x, b.sample(1.0, 0.02));
    differs |= x != c.sample(1.0, 0.02);
  }
  EXPECT_TRUE(differs);
}

TEST(NoisyChannel, StatisticsBiasAndQuantisation) {
  NoisyChannel ch({0.5, 2.0, 0.0, 0.0}, 7);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = ch.sample(10.0, 0.01);
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n, std = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 12.0, 0.01);
  EXPECT_NEAR(std, 0.5, 0.005);
  NoisyChannel q({0.0, 0.0, 0.0, 0.25}, 1);
  EXPECT_DOUBLE_EQ(q.sample(1.13, 0.01), 1.25);
  EXPECT_DOUBLE_EQ(q.sample(-0.37, 0.01), -0.25);
}

TEST(NoisyChannel, RandomWalkGrowsWithTheSquareRootOfTime) {
  // Across many independent channels, the walk's variance after T seconds is sigma^2 T.
  const double sigma = 0.1, duration_s = 100.0, dt = 0.1;
  double sum2 = 0;
  const int channels = 2000;
  for (int c = 0; c < channels; ++c) {
    NoisyChannel ch({0.0, 0.0, sigma, 0.0}, derive_seed(5, std::to_string(c)));
    for (int i = 0; i < static_cast<int>(duration_s / dt); ++i) ch.sample(0.0, dt);
    sum2 += ch.walk() * ch.walk();
  }
  EXPECT_NEAR(std::sqrt(sum2 / channels), sigma * std::sqrt(duration_s), 0.05 * sigma * std::sqrt(duration_s));
}

TEST(AhrsModel, LevelAtRestMeasuresMinusGravityAndTheEarthField) {
  auto c = test::lauv_4fin();
  c.sensors.ahrs = AhrsParams{};  // noise-free
  AhrsModel ahrs(c.sensors.ahrs, c.environment, 1);
  const AhrsSample s = ahrs.sample(level_at(5.0), 0.02);
  EXPECT_NEAR((s.specific_force_m_s2 - Vector3(0, 0, -9.81)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.magnetic_field_T - c.environment.magnetic_field_ned_T).norm(), 0.0, 1e-15);
  // Heading east: the field's north component appears on body -y.
  VehicleState east = level_at(5.0);
  east.euler = {0, 0, std::numbers::pi / 2};
  east.body_to_earth = rotation_from_euler(east.euler);
  const AhrsSample e = ahrs.sample(east, 0.02);
  EXPECT_NEAR(e.magnetic_field_T.y(), -c.environment.magnetic_field_ned_T.x(), 1e-15);
  EXPECT_NEAR(e.euler.psi_rad, std::numbers::pi / 2, 1e-12);
}

TEST(AhrsModel, SpecificForceIncludesTheLeverArm) {
  AhrsParams p;
  p.position_m = Vector3(0.5, 0.0, 0.0);
  const auto& env = test::lauv_4fin().environment;
  VehicleState s = level_at(5.0);
  s.nu << 0, 0, 0, 0, 0, 2.0;  // spinning in yaw at 2 rad/s: centripetal -r^2 x
  EXPECT_NEAR(AhrsModel::true_specific_force(p, env, s).x(), -4.0 * 0.5, 1e-12);
  s.nu << 1.0, 0, 0, 0, 0, 0;
  s.nu_dot << 0.5, 0, 0, 0, 0, 0;  // accelerating forward
  EXPECT_NEAR(AhrsModel::true_specific_force(p, env, s).x(), 0.5, 1e-12);
}

TEST(DepthSensorModel, PressureFromDepth) {
  auto c = test::lauv_4fin();
  c.sensors.depth = DepthSensorParams{};
  DepthSensorModel depth(c.sensors.depth, c.environment, 1);
  const DepthSample s = depth.sample(level_at(10.0), 0.1);
  EXPECT_NEAR(s.pressure_Pa, 101325.0 + 1025.0 * 9.81 * 10.0, 1e-6);
  EXPECT_NEAR(s.depth_m, 10.0, 1e-9);
  EXPECT_NEAR(s.temperature_degC, 18.0 - 0.5, 1e-9);
  // Out of the water it reads the atmosphere.
  EXPECT_NEAR(depth.sample(level_at(-0.5), 0.1).pressure_Pa, 101325.0, 1e-6);
}

TEST(GpsModel, FixOnlyWithTheAntennaOutOfTheWater) {
  auto c = test::lauv_4fin();
  c.sensors.gps.horizontal_position_m = NoiseParams{};
  GpsModel gps(c.sensors.gps, c.environment, 1);
  EXPECT_FALSE(gps.sample(level_at(2.0), 1.0).has_fix);
  // Surfaced (antenna 0.12 m above the CB, CB 0.05 m deep): no fix until the receiver has
  // been dry for the reacquisition time, then a fix at the vehicle's position.
  GpsSample s;
  int seconds = 0;
  while (!(s = gps.sample(level_at(0.05), 1.0)).has_fix && seconds < 100) ++seconds;
  EXPECT_EQ(seconds, 2);  // dry for 1, 2, 3 s: fix at the third sample
  double lat, lon;
  ned_to_geodetic(c.environment, 10.0 - 0.1, -5.0, lat, lon);
  EXPECT_NEAR(s.latitude_deg, lat, 1e-12);
  EXPECT_NEAR(s.longitude_deg, lon, 1e-12);
  EXPECT_NEAR((lat - c.environment.origin_latitude_deg) * 111319.5, 9.9, 0.01);
  EXPECT_EQ(s.satellites, 9);
  EXPECT_FALSE(gps.sample(level_at(1.0), 1.0).has_fix);  // dives: lost at once
}

}  // namespace
}  // namespace lauv::sim
