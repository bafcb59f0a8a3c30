// 3DM-GX3 twin physics: the 0xCC frame from sim::AhrsModel in the device's conventions:
// specific force in g (level at rest (0, 0, -1)), body rates, field in Gauss, M = NED to
// sensor with a magnetic heading, 62.5 kHz timer. Checked through DUNE's own decoding.
#include <gtest/gtest.h>

#include <cmath>

#include "gx3_dune_decoder.h"
#include "keller_ahrs_harness.h"
#include "microstrain_3dm_gx3_twin.h"

namespace lauv::test {
namespace {

const Bytes kCC = hex("CC");

struct Gx3 {
  SerialWorld world;
  RecordingSink sink;
  shim::Microstrain3dmGx3Twin twin;
  Gx3(shim::Microstrain3dmGx3Params params, sim::AhrsParams sensor, const sim::EnvironmentParams& env,
      std::uint64_t seed = 3)
      : world(with(env)), twin(params, sensor, world.environment, seed, &sink) {}
  static SerialWorld with(const sim::EnvironmentParams& env) {
    SerialWorld w;
    w.environment = env;
    return w;
  }
  Bytes poll(double t_s) {
    world.truth.time_s = t_s;
    return exchange(twin, world, sink, kCC, t_s, 0.02);
  }
  DuneGx3Sample sample(double t_s) {
    const auto s = dune_decode_cc(poll(t_s));
    EXPECT_TRUE(s.has_value());
    return s.value_or(DuneGx3Sample{});
  }
};

// The spec's frames assume standard gravity and the field it lists.
sim::EnvironmentParams spec_environment(const sim::Vector3& field_ned_T) {
  sim::EnvironmentParams env = lauv_4fin().environment;
  env.gravity_m_s2 = 9.80665;
  env.magnetic_field_ned_T = field_ned_T;
  return env;
}

TEST(Gx3Physics, LevelHeadingNorthAtRestIsSpecFrame1) {
  Gx3 g({}, {}, spec_environment(sim::Vector3(0.2e-4, 0.0, 0.4e-4)));  // noise-free sensor at the CB
  g.world.set_attitude(0.0, 0.0, 0.0);
  EXPECT_EQ(g.poll(1.0), hex("CC 00 00 00 00 00 00 00 00 BF 80 00 00 00 00 00 "
                             "00 00 00 00 00 00 00 00 00 3E 4C CC CD 00 00 00 "
                             "00 3E CC CC CD 3F 80 00 00 00 00 00 00 00 00 00 "
                             "00 00 00 00 00 3F 80 00 00 00 00 00 00 00 00 00 "
                             "00 00 00 00 00 3F 80 00 00 00 00 F4 24 0A 26"));
}

TEST(Gx3Physics, Roll10Pitch5Yaw30IsSpecFrame2) {
  const sim::EulerAngles attitude{10.0 * kDeg, 5.0 * kDeg, 30.0 * kDeg};
  // A field that reads (0.15, -0.05, 0.38) G in the sensor frame at this attitude.
  const sim::Vector3 field_ned_T = sim::rotation_from_euler(attitude) * sim::Vector3(0.15e-4, -0.05e-4, 0.38e-4);
  shim::Microstrain3dmGx3Params true_north;
  true_north.magnetic_heading = false;  // the spec's M uses yaw 30 deg as given
  Gx3 g(true_north, {}, spec_environment(field_ned_T));
  g.world.set_attitude(attitude.phi_rad, attitude.theta_rad, attitude.psi_rad);
  g.world.truth.nu << 0, 0, 0, 0.01, -0.02, 0.05;
  const double t = 0x01234567 / 62500.0 + 1e-9;
  const Bytes frame = g.poll(t);
  EXPECT_EQ(frame, hex("CC 3D B2 7E B6 BE 31 23 9B BF 7B 26 C4 3C 23 D7 "
                       "0A BC A3 D7 0A 3D 4C CC CD 3E 19 99 9A BD 4C CC "
                       "CD 3E C2 8F 5C 3F 5C DB DE 3E FF 06 9E BD B2 7E "
                       "B6 BE F5 66 6D 3F 5C 45 84 3E 31 23 9B 3E 25 06 "
                       "34 BD DC 18 22 3F 7B 26 C4 01 23 45 67 23 4C"));
  const auto s = dune_decode_cc(frame);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->phi_rad / kDeg, 10.0, 1e-3);
  EXPECT_NEAR(s->theta_rad / kDeg, 5.0, 1e-3);
  EXPECT_NEAR(s->psi_rad / kDeg, 30.0, 1e-3);
  EXPECT_NEAR(s->acceleration_m_s2[0], 0.8547, 1e-4);
  EXPECT_NEAR(s->acceleration_m_s2[1], -1.6964, 1e-4);
  EXPECT_NEAR(s->acceleration_m_s2[2], -9.6209, 1e-4);
}

TEST(Gx3Physics, DunesEulerAnglesFollowTheTruthAcrossAttitudes) {
  shim::Microstrain3dmGx3Params true_north;
  true_north.magnetic_heading = false;
  Gx3 g(true_north, {}, lauv_4fin().environment);
  double t = 1.0;
  for (const double phi : {-60.0, -5.0, 0.0, 20.0, 170.0})
    for (const double theta : {-80.0, -10.0, 0.0, 15.0, 85.0})
      for (const double psi : {-179.0, -90.0, 0.0, 45.0, 135.0, 180.0}) {
        g.world.set_attitude(phi * kDeg, theta * kDeg, psi * kDeg);
        const auto s = g.sample(t += 0.02);
        EXPECT_NEAR(s.phi_rad / kDeg, phi, 1e-3) << phi << " " << theta << " " << psi;
        EXPECT_NEAR(s.theta_rad / kDeg, theta, 1e-3);
        EXPECT_NEAR(std::remainder(s.psi_rad / kDeg - psi, 360.0), 0.0, 1e-3);
      }
}

TEST(Gx3Physics, SignsNoseUpRollStarboardAndTheSpecificForce) {
  Gx3 g({}, {}, spec_environment(sim::Vector3(0.2e-4, 0.0, 0.4e-4)));
  g.world.set_attitude(0.0, 10.0 * kDeg, 0.0);  // nose up: +theta, gravity along -x of the sensor
  auto s = g.sample(1.0);
  EXPECT_NEAR(s.theta_rad / kDeg, 10.0, 1e-4);
  EXPECT_NEAR(s.acceleration_m_s2[0], 9.80665 * std::sin(10.0 * kDeg), 1e-5);
  EXPECT_NEAR(s.acceleration_m_s2[2], -9.80665 * std::cos(10.0 * kDeg), 1e-5);
  EXPECT_NEAR(s.m[2], -std::sin(10.0 * kDeg), 1e-7);  // M13 = -sin(theta)
  g.world.set_attitude(20.0 * kDeg, 0.0, 0.0);  // starboard down
  s = g.sample(1.02);
  EXPECT_NEAR(s.phi_rad / kDeg, 20.0, 1e-4);
  EXPECT_NEAR(s.acceleration_m_s2[1], -9.80665 * std::sin(20.0 * kDeg), 1e-5);
  // Accelerating forward at 0.5 m/s^2, level: the specific force grows along +x.
  g.world.set_attitude(0.0, 0.0, 0.0);
  g.world.truth.nu_dot << 0.5, 0, 0, 0, 0, 0;
  s = g.sample(1.04);
  EXPECT_NEAR(s.acceleration_m_s2[0], 0.5, 1e-6);
  EXPECT_NEAR(s.acceleration_m_s2[2], -9.80665, 1e-5);
}

TEST(Gx3Physics, BodyRatesPassThroughAndTheLeverArmAddsCentripetalForce) {
  sim::AhrsParams forward;
  forward.position_m = sim::Vector3(0.25, 0.0, 0.0);  // the config's mounting, ahead of the CB
  Gx3 g({}, forward, spec_environment(sim::Vector3(0.2e-4, 0.0, 0.4e-4)));
  g.world.truth.nu << 0, 0, 0, 0.02, -0.03, 0.4;
  const auto s = g.sample(1.0);
  EXPECT_NEAR(s.angular_velocity_rad_s[0], 0.02, 1e-7);
  EXPECT_NEAR(s.angular_velocity_rad_s[1], -0.03, 1e-7);
  EXPECT_NEAR(s.angular_velocity_rad_s[2], 0.4, 1e-7);
  const sim::Vector3 w(0.02, -0.03, 0.4), r(0.25, 0.0, 0.0);
  const sim::Vector3 centripetal = w.cross(w.cross(r));
  EXPECT_NEAR(s.acceleration_m_s2[0], centripetal.x(), 1e-5);
  EXPECT_NEAR(s.acceleration_m_s2[1], centripetal.y(), 1e-5);
}

TEST(Gx3Physics, FieldInGaussInTheSensorFrameAndAMagneticHeading) {
  // WMM2025 at the Porto origin on 2027.0: declination -0.7905 deg (GeographicLib's MagneticField tool).
  const sim::EnvironmentParams env = lauv_4fin().environment;
  Gx3 g({}, {}, env);
  const double declination = std::atan2(env.magnetic_field_ned_T.y(), env.magnetic_field_ned_T.x());
  EXPECT_NEAR(declination / kDeg, -0.7905, 1e-3);
  g.world.set_attitude(0.0, 0.0, 90.0 * kDeg);  // heading east
  const auto s = g.sample(1.0);
  // Facing east, the sensor's x axis sees the field's east part, its y axis minus the north part.
  EXPECT_NEAR(s.magnetic_field_G[0], env.magnetic_field_ned_T.y() * 1e4, 1e-6);
  EXPECT_NEAR(s.magnetic_field_G[1], -env.magnetic_field_ned_T.x() * 1e4, 1e-6);
  EXPECT_NEAR(s.magnetic_field_G[2], env.magnetic_field_ned_T.z() * 1e4, 1e-6);
  // The heading is measured from magnetic north.
  EXPECT_NEAR(s.psi_rad, 90.0 * kDeg - declination, 1e-6);
  // The heading the field itself gives agrees with the orientation matrix.
  EXPECT_NEAR(std::atan2(-s.magnetic_field_G[1], s.magnetic_field_G[0]), s.psi_rad, 1e-5);
}

TEST(Gx3Physics, ConfiguredNoiseAroundTheTruthDeterministicPerSeed) {
  const auto& sensor = lauv_4fin().sensors.ahrs;
  Gx3 a({}, sensor, lauv_4fin().environment, 9), b({}, sensor, lauv_4fin().environment, 9);
  const double g_env = lauv_4fin().environment.gravity_m_s2;
  double sum = 0.0, sum2 = 0.0, roll_sum2 = 0.0;
  const int n = 500;
  for (int i = 0; i < n; ++i) {
    const double t = 1.0 + 0.02 * i;
    const Bytes fa = a.poll(t), fb = b.poll(t);
    ASSERT_EQ(fa, fb);
    const auto s = dune_decode_cc(fa);
    ASSERT_TRUE(s.has_value());
    const double ex = s->acceleration_m_s2[2] + g_env;
    sum += ex;
    sum2 += ex * ex;
    roll_sum2 += s->phi_rad * s->phi_rad;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 0.01);
  EXPECT_NEAR(sd, 0.02, 0.004);                          // m/s^2
  EXPECT_NEAR(std::sqrt(roll_sum2 / n), 0.0017, 0.0004);  // rad
}

TEST(Gx3Physics, TimerTicksAt62500HzFromPowerUpAndWraps) {
  Gx3 g({}, {}, lauv_4fin().environment);
  EXPECT_NEAR(g.sample(2.5).time_s, 2.5, 1.0 / 62500.0);
  const double wrap_s = 4294967296.0 / 62500.0;  // 68719.47 s
  const auto s = g.sample(wrap_s + 10.0);
  EXPECT_NEAR(s.time_s, 10.0, 1e-4);
}

}  // namespace
}  // namespace lauv::test
