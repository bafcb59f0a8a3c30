// Keller twin physics: P1 = absolute pressure at the sensor minus the F95 zero, in bar, such
// that DUNE's depth (9.948451 m/bar in float32) is the sensor's true depth; the zero's
// persistence; TOB1 from the water temperature; the configured noise.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "keller_ahrs_harness.h"
#include "keller_dune_parser.h"
#include "keller_twin.h"

namespace lauv::test {
namespace {

const Bytes kF48 = hex("FA 30 04 43");
const Bytes kF69 = hex("FA 45 E3 82");
const Bytes kF73P1 = hex("FA 49 01 A1 A7");
const Bytes kF73Tob1 = hex("FA 49 04 A2 67");
const Bytes kF95Zero = hex("FA 5F 00 01 68");

struct Keller {
  SerialWorld world;
  RecordingSink sink;
  shim::KellerTwin twin;
  double t = 1.0;
  explicit Keller(shim::KellerParams params = {}, sim::DepthSensorParams sensor = {}, std::uint64_t seed = 7)
      : twin(params, sensor, world.environment, seed, &sink) {
    read(kF48);
    read(kF69);
  }
  // One exchange 0.1 s after the previous one; the reply's data, checked as DUNE would.
  Bytes read(const Bytes& request) {
    t += 0.1;
    const Bytes wire = exchange(twin, world, sink, request, t);
    EXPECT_TRUE(dune_accepts(wire, request)) << hex_of(wire);
    const auto reply = dune_parse_keller_reply(wire, request.size());
    return reply ? reply->data : Bytes{};
  }
  float p1_bar() { return be_float(read(kF73P1), 0); }
  float tob1_degC() { return be_float(read(kF73Tob1), 0); }
  void zero() { EXPECT_EQ(read(kF95Zero), Bytes{0x00}); }
  void at_depth(double z_m) { world.truth.position_ned_m.z() = z_m; }
};

TEST(KellerPhysics, UnzeroedAbsoluteSensorReadsTheAirAbout10m) {
  Keller k;
  k.at_depth(0.0);
  EXPECT_FLOAT_EQ(k.p1_bar(), 1.01325f);
  EXPECT_NEAR(dune_depth_m(1.01325f), 10.080, 1e-3);
  // Above the surface (the sensor out of the water): still the air's pressure.
  k.at_depth(-0.3);
  EXPECT_FLOAT_EQ(k.p1_bar(), 1.01325f);
}

TEST(KellerPhysics, AfterZeroingDunesDepthIsTheTrueDepth) {
  Keller k;
  k.at_depth(0.0);
  k.zero();
  EXPECT_EQ(k.p1_bar(), 0.0f);
  EXPECT_DOUBLE_EQ(k.twin.p1_zero_Pa(), 101325.0);
  for (const double z : {0.1, 0.5, 2.0, 4.9742, 10.0, 20.0, 50.0, 100.0}) {
    k.at_depth(z);
    const float p1 = k.p1_bar();
    EXPECT_NEAR(p1, z * 1025.0 * 9.80665 / 1e5, 1e-6 * std::max(1.0, z)) << z;
    EXPECT_NEAR(dune_depth_m(p1), z, 2e-5 * std::max(1.0, z)) << z;
    // What it tells a live view: the depth DUNE makes of the reply (its 1025 kg/m^3, standard gravity).
    EXPECT_NEAR(k.sink.measurements.at("keller/depth_m"), dune_depth_m(p1), 1e-5 * std::max(1.0, z)) << z;
    EXPECT_NEAR(p1 / z, 1.0 / 9.948451, 1e-6) << "9.948451 m per bar";
  }
}

TEST(KellerPhysics, PressureIsTakenAtTheSensorNotTheCentreOfBuoyancy) {
  sim::DepthSensorParams aft;
  aft.position_m = sim::Vector3(-0.2, 0.0, 0.0);  // the config's location, behind the CB
  Keller k({}, aft);
  k.at_depth(0.0);
  k.zero();
  k.at_depth(5.0);
  k.world.set_attitude(0.0, 20.0 * std::numbers::pi / 180.0, 0.0);  // nose up: the tail goes deeper
  EXPECT_NEAR(dune_depth_m(k.p1_bar()), 5.0 + 0.2 * std::sin(20.0 * std::numbers::pi / 180.0), 1e-4);
}

TEST(KellerPhysics, WithoutTheOnboardMatchTheCellSeesTheEnvironmentsRhoG) {
  shim::KellerParams raw;
  raw.match_onboard_depth_conversion = false;
  Keller k(raw);
  k.at_depth(0.0);
  k.zero();
  k.at_depth(10.0);
  const double rho_g = k.world.environment.water_density_kg_m3 * k.world.environment.gravity_m_s2;
  EXPECT_NEAR(k.p1_bar(), 10.0 * rho_g / 1e5, 1e-6);
  EXPECT_NEAR(dune_depth_m(k.p1_bar()), 10.0 * k.world.environment.gravity_m_s2 / 9.80665, 1e-4);
}

TEST(KellerPhysics, TheZeroSurvivesDuneRestartsAndPowerCyclesUntilCmd1) {
  Keller k;
  k.at_depth(0.0);
  k.zero();
  k.at_depth(3.0);
  const float at_3m = k.p1_bar();
  EXPECT_NEAR(dune_depth_m(at_3m), 3.0, 1e-4);
  // DUNE restarts: port closed and reopened, F48 + F69 again (STAT 1).
  k.twin.on_port_reopened(k.t + 0.05);
  EXPECT_EQ(k.read(kF48)[5], 1);
  k.read(kF69);
  EXPECT_EQ(k.p1_bar(), at_3m);
  // A power cycle: uninitialised again, but the zero is in non-volatile memory.
  k.twin.reset(k.t + 0.05);
  k.t += 0.5;
  EXPECT_EQ(k.read(kF48)[5], 0);
  k.read(kF69);
  EXPECT_EQ(k.p1_bar(), at_3m);
  EXPECT_DOUBLE_EQ(k.twin.p1_zero_Pa(), 101325.0);
  // CMD 1: back to the factory zero (absolute).
  EXPECT_EQ(k.read(shim::keller_request(250, 95, {1})), Bytes{0x00});
  EXPECT_NEAR(k.p1_bar(), 1.01325 + 3.0 * 1025 * 9.80665 / 1e5, 1e-6);
}

TEST(KellerPhysics, ZeroingAwayFromTheSurfaceMakesThatDepthRead0) {
  Keller k;
  k.at_depth(1.5);
  k.zero();
  EXPECT_EQ(k.p1_bar(), 0.0f);
  k.at_depth(2.5);
  EXPECT_NEAR(dune_depth_m(k.p1_bar()), 1.0, 1e-4);
  EXPECT_TRUE(k.sink.has_event("zeroing"));
}

TEST(KellerPhysics, SetPointVariantAndGaugeFactoryZero) {
  shim::KellerParams gauge;
  gauge.factory_zero_Pa = 101325.0;  // a gauge-type cell reads 0 in air from the start
  Keller k(gauge);
  k.at_depth(0.0);
  EXPECT_EQ(k.p1_bar(), 0.0f);
  // F95 CMD 0 with a 4-byte set-point: the current P1 reads that value.
  const float set_bar = 0.25f;
  const auto bits = std::bit_cast<std::uint32_t>(set_bar);
  const Bytes req = shim::keller_request(250, 95, {0, static_cast<std::uint8_t>(bits >> 24), static_cast<std::uint8_t>(bits >> 16),
                                                   static_cast<std::uint8_t>(bits >> 8), static_cast<std::uint8_t>(bits)});
  EXPECT_EQ(k.read(req), Bytes{0x00});
  EXPECT_FLOAT_EQ(k.p1_bar(), 0.25f);
}

TEST(KellerPhysics, Tob1IsTheWaterTemperatureAtTheSensor) {
  Keller k;  // config water: 18 degC at the surface, -0.05 degC/m
  k.at_depth(0.0);
  EXPECT_FLOAT_EQ(k.tob1_degC(), 18.0f);
  k.at_depth(20.0);
  EXPECT_NEAR(k.tob1_degC(), 17.0, 1e-5);
  // Channel 3 (T) agrees; channels 2 and 5 belong to a second cell that is not fitted.
  EXPECT_NEAR(be_float(k.read(shim::keller_request(250, 73, {3})), 0), 17.0, 1e-5);
  EXPECT_EQ(be_float(k.read(shim::keller_request(250, 73, {2})), 0), 0.0f);
  // Every reply's STAT byte is 0 in normal operation.
  EXPECT_EQ(k.read(kF73P1)[4], 0);
}

TEST(KellerPhysics, ConfiguredNoiseAroundTheTruthAndDeterministicPerSeed) {
  const auto& sensor = lauv_4fin().sensors.depth;  // 20 Pa std, 1 Pa quantum; 0.01 degC
  Keller a({}, sensor, 5), b({}, sensor, 5);
  for (Keller* k : {&a, &b}) {
    k->at_depth(0.0);
    k->zero();
    k->at_depth(10.0);
  }
  double sum = 0.0, sum2 = 0.0;
  const int n = 600;
  for (int i = 0; i < n; ++i) {
    const float pa = a.p1_bar(), pb = b.p1_bar();
    ASSERT_EQ(pa, pb);  // same seed, same bytes
    const double err_Pa = static_cast<double>(pa) * 1e5 - 10.0 * 1025 * 9.80665;
    sum += err_Pa;
    sum2 += err_Pa * err_Pa;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // The zero itself was one noisy sample: the mean is off by at most a few sigma of it.
  EXPECT_LT(std::abs(mean), 80.0);
  EXPECT_NEAR(sd, 20.0 * 1025 * 9.80665 / (1025 * 9.81), 3.0);
  EXPECT_NEAR(a.tob1_degC(), 17.5, 0.05);
  Keller c({}, sensor, 6);
  c.at_depth(0.0);
  c.zero();
  c.at_depth(10.0);
  bool differs = false;
  for (int i = 0; i < 5; ++i) differs = differs || c.p1_bar() != a.p1_bar();
  EXPECT_TRUE(differs) << "another seed, other noise";
}

}  // namespace
}  // namespace lauv::test
