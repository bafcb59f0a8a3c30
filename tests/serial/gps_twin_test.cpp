// The NMEA GPS twin's behaviour: no fix with the antenna under water, a fix at the surface
// (after the reacquisition time) at the position of the truth, the epoch's sentence order
// and period, UTC from the virtual clock, course and speed over ground, accuracy fields,
// the driver's capture replayed, rate commands, reset, determinism, and every line valid.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "nmea_gps_twin.h"
#include "nmea_twin_harness.h"
#include "random.h"
#include "sensor_models.h"

namespace lauv::test::nmea_twins {
namespace {

std::vector<std::string> fields_of(const Written& w) {
  return nmea::parse_line(w.text.substr(0, w.text.size() - 2)).fields;
}

double degrees_of(const std::string& ddmm, const std::string& hemisphere, int degree_digits) {
  const double deg = std::stod(ddmm.substr(0, degree_digits));
  const double minutes = std::stod(ddmm.substr(degree_digits));
  const double value = deg + minutes / 60.0;
  return hemisphere == "S" || hemisphere == "W" ? -value : value;
}

sim::GpsParams noise_free_gps() {
  sim::GpsParams p = lauv_4fin().sensors.gps;
  p.horizontal_position_m = sim::NoiseParams{};
  return p;
}

struct Epoch {
  double t_s;
  std::vector<Written> lines;
};

// Groups the writes into epochs (writes sent at the same time).
std::vector<Epoch> epochs_of(const RecordingSink& sink) {
  std::vector<Epoch> out;
  for (const auto& w : sink.writes) {
    if (out.empty() || std::abs(out.back().t_s - w.t_s) > 1e-9) out.push_back({w.t_s, {}});
    out.back().lines.push_back(w);
  }
  return out;
}

TEST(GpsTwin, SubmergedNoFixInTheSpecsForm) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 5);
  RecordingSink sink;
  shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &sink);
  gps.set_output(&sink);
  run(gps, world, sink, 0.0, 30.0);
  const auto epochs = epochs_of(sink);
  ASSERT_EQ(epochs.size(), 29u);  // t = 1 ... 29
  for (const auto& e : epochs) {
    ASSERT_EQ(e.lines.size(), 3u);
    const long second = std::lround(e.t_s - 0.05);
    const std::string hhmmss = fmt::format("0000{:02}.00", second);
    EXPECT_EQ(e.lines[0].text, "$GPVTG,,T,,M,,N,,K,N*2C\r\n");
    EXPECT_EQ(e.lines[1].text, nmea::sentence(fmt::format("GPZDA,{},13,12,2026,00,00", hhmmss)));
    EXPECT_EQ(e.lines[2].text,
              nmea::sentence(fmt::format("PUBX,00,{},0000.00000,N,00000.00000,E,0.000,NF,5303302,3750001,0.000,0.00,"
                                         "0.000,,99.99,99.99,99.99,0,0,0",
                                         hhmmss)));
  }
  EXPECT_FALSE(gps.has_fix());
  expect_all_well_formed(sink);
}

TEST(GpsTwin, FixAtTheSurfaceAfterReacquisitionWithThePositionOfTheTruth) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(120.0, -80.0, 0.0);  // floating
  RecordingSink sink;
  const sim::GpsParams sensor = noise_free_gps();
  shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, sensor, world.environment, 1, &sink);
  gps.set_output(&sink);
  run(gps, world, sink, 0.0, 10.0);
  const auto pubx = sink.with_address("PUBX");
  ASSERT_EQ(pubx.size(), 9u);
  // Out of the water since t = 0: the first fix once reacquire_time_s (3 s) has passed.
  for (const auto& w : pubx) {
    const auto f = fields_of(w);
    const bool expect_fix = w.t_s > sensor.reacquire_time_s;
    EXPECT_EQ(f.at(8), expect_fix ? "G3" : "NF") << w.t_s;
    if (!expect_fix) continue;
    const sim::Vector3 antenna = world.truth.position_ned_m + sensor.antenna_position_m;
    double lat = 0, lon = 0;
    sim::ned_to_geodetic(world.environment, antenna.x(), antenna.y(), lat, lon);
    EXPECT_NEAR(degrees_of(f.at(3), f.at(4), 2), lat, 1e-6 / 60.0 + 1e-12);
    EXPECT_NEAR(degrees_of(f.at(5), f.at(6), 3), lon, 1e-6 / 60.0 + 1e-12);
    EXPECT_EQ(f.at(7), nmea::fixed(52.0 - antenna.z(), 3));  // antenna 0.12 m above the sea
    EXPECT_EQ(f.at(18), "9");
    EXPECT_EQ(f.size(), 21u);  // DUNE needs >= 21 fields
  }
  EXPECT_TRUE(gps.has_fix());
  EXPECT_TRUE(sink.has_event("gps_fix"));
  expect_all_well_formed(sink);
}

TEST(GpsTwin, DiveLosesTheFixAndResurfacingReacquires) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 0);
  RecordingSink sink;
  shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &sink);
  gps.set_output(&sink);
  run(gps, world, sink, 0.0, 10.0);
  EXPECT_TRUE(gps.has_fix());
  world.truth.position_ned_m.z() = 2.0;
  run(gps, world, sink, 10.0, 20.5);
  EXPECT_FALSE(gps.has_fix());
  for (const auto& w : sink.with_address("PUBX"))
    if (w.t_s > 10.0) {
      EXPECT_EQ(fields_of(w).at(8), "NF");
    }
  world.truth.position_ned_m.z() = 0.0;  // surfaces at 20.5 s
  sink.clear();
  run(gps, world, sink, 20.5, 30.5);
  const auto pubx = sink.with_address("PUBX");
  ASSERT_EQ(pubx.size(), 10u);  // 21 ... 30
  for (const auto& w : pubx) {
    // GpsModel credits each dry epoch with the interval since the previous one: the epochs at
    // 21, 22 and 23 s make the 3 s of reacquisition.
    EXPECT_EQ(fields_of(w).at(8), w.t_s > 23.0 ? "G3" : "NF") << w.t_s;
  }
  EXPECT_TRUE(sink.has_event("gps_fix_lost"));
}

TEST(GpsTwin, SentenceOrderAndPeriod) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 0);
  RecordingSink sink;
  shim::NmeaGpsParams params;
  shim::NmeaGpsTwin gps(params, lauv_4fin().sensors.gps, world.environment, 1, &sink);
  gps.set_output(&sink);
  run(gps, world, sink, 0.0, 60.0);
  const auto epochs = epochs_of(sink);
  ASSERT_EQ(epochs.size(), 59u);
  for (std::size_t i = 0; i < epochs.size(); ++i) {
    const auto& e = epochs[i];
    ASSERT_EQ(e.lines.size(), 3u);
    EXPECT_EQ(e.lines[0].text.rfind("$GPVTG,", 0), 0u);
    EXPECT_EQ(e.lines[1].text.rfind("$GPZDA,", 0), 0u);
    EXPECT_EQ(e.lines[2].text.rfind("$PUBX,00,", 0), 0u);
    // On the whole UTC second plus the output latency.
    EXPECT_NEAR(e.t_s, static_cast<double>(i + 1) + params.output_latency_s, 1e-9);
    if (i > 0) {
      EXPECT_NEAR(e.t_s - epochs[i - 1].t_s, 1.0, 1e-9);
    }
    // ZDA and PUBX carry the same epoch time.
    EXPECT_EQ(fields_of(e.lines[1]).at(1), fields_of(e.lines[2]).at(2));
  }
  // Only the names DUNE parses, talker exactly GP, no PUBX other than 00.
  for (const auto& w : sink.writes) {
    const std::string address = fields_of(w).at(0);
    EXPECT_TRUE(address == "GPVTG" || address == "GPZDA" || address == "PUBX") << w.text;
    if (address == "PUBX") {
      EXPECT_EQ(fields_of(w).at(1), "00");
    }
  }
  expect_all_well_formed(sink);
}

TEST(GpsTwin, UtcFromTheVirtualClockAndTheConfiguredEpoch) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::NmeaGpsParams params;
  params.utc_at_t0_s = 1797120000.0 + 86400.0 * 18 + 3600.0 + 0.5;  // 2026-12-31T01:00:00.5Z at t = 0
  shim::NmeaGpsTwin gps(params, lauv_4fin().sensors.gps, world.environment, 1, &sink);
  gps.set_output(&sink);
  run(gps, world, sink, 0.0, 3.0);
  const auto zda = sink.with_address("GPZDA");
  ASSERT_EQ(zda.size(), 2u);
  // Epochs on whole UTC seconds: virtual t = 1.5 and 2.5.
  EXPECT_NEAR(zda[0].t_s, 1.5 + params.output_latency_s, 1e-9);
  EXPECT_EQ(zda[0].text, nmea::sentence("GPZDA,010002.00,31,12,2026,00,00"));
  EXPECT_EQ(zda[1].text, nmea::sentence("GPZDA,010003.00,31,12,2026,00,00"));

  // Default: 2026-12-13T00:00:00Z at t = 0.
  RecordingSink default_sink;
  shim::NmeaGpsTwin default_gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &default_sink);
  default_gps.set_output(&default_sink);
  run(default_gps, world, default_sink, 0.0, 2.0);
  EXPECT_EQ(default_sink.with_address("GPZDA").at(0).text, nmea::sentence("GPZDA,000001.00,13,12,2026,00,00"));
}

TEST(GpsTwin, CourseAndSpeedFromVelocityOverGround) {
  struct Case {
    sim::Vector3 velocity;
    const char* course;
    const char* knots;
    const char* kmh;
  };
  const Case cases[] = {{sim::Vector3(0, -3, 0), "270.00", "5.832", "10.800"},
                        {sim::Vector3(-1, 0, 0.3), "180.00", "1.944", "3.600"},
                        {sim::Vector3(1e-4, -1e-9, 0), "0.00", "0.000", "0.000"},  // never "360.00"
                        {sim::Vector3(1.5, 1.5 * std::sqrt(3.0), 0), "60.00", "5.832", "10.800"}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.course);
    SerialWorld world = nmea_world();
    world.truth.position_ned_m = sim::Vector3(0, 0, 0);
    world.truth.velocity_over_ground_ned_m_s = c.velocity;
    RecordingSink sink;
    shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &sink);
    gps.set_output(&sink);
    run(gps, world, sink, 0.0, 5.0);
    const auto vtg = sink.with_address("GPVTG");
    ASSERT_EQ(vtg.size(), 4u);
    const auto f = fields_of(vtg.back());  // the epoch at 4 s has a fix
    EXPECT_EQ(f.at(1), c.course);
    EXPECT_EQ(f.at(2), "T");
    EXPECT_EQ(f.at(5), c.knots);
    EXPECT_EQ(f.at(7), c.kmh);
    EXPECT_EQ(f.at(9), "A");
    const auto p = fields_of(sink.with_address("PUBX").back());
    EXPECT_EQ(p.at(11), c.kmh);
    EXPECT_EQ(p.at(12), c.course);
    EXPECT_EQ(p.at(13), nmea::fixed(c.velocity.z(), 3));  // positive down
  }
}

TEST(GpsTwin, AccuracyAndDopFieldsConsistentWithTheFix) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 0);
  RecordingSink sink;
  const sim::GpsParams sensor = lauv_4fin().sensors.gps;  // 1.5 m position noise per axis
  shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, sensor, world.environment, 1, &sink);
  gps.set_output(&sink);
  run(gps, world, sink, 0.0, 200.0);
  double sum_sq = 0;
  int n = 0;
  for (const auto& w : sink.with_address("PUBX")) {
    const auto f = fields_of(w);
    if (f.at(8) != "G3") continue;
    const double hacc = std::stod(f.at(9)), vacc = std::stod(f.at(10));
    EXPECT_NEAR(hacc, std::sqrt(2.0) * 1.5, 0.05);  // the 2-D RMS of the noise it has
    EXPECT_LE(hacc, 40.0);                          // DUNE's limit on lauv-xplore-1
    EXPECT_GT(vacc, hacc);
    EXPECT_EQ(f.at(15), nmea::fixed(sensor.hdop, 2));
    EXPECT_GT(std::stod(f.at(16)), 0.0);
    double lat0 = 0, lon0 = 0;
    const sim::Vector3 antenna = sensor.antenna_position_m;
    sim::ned_to_geodetic(world.environment, antenna.x(), antenna.y(), lat0, lon0);
    const double dn = (degrees_of(f.at(3), f.at(4), 2) - lat0) * std::numbers::pi / 180.0 * 6378137.0;
    const double de = (degrees_of(f.at(5), f.at(6), 3) - lon0) * std::numbers::pi / 180.0 * 6378137.0 *
                      std::cos(world.environment.origin_latitude_deg * std::numbers::pi / 180.0);
    sum_sq += dn * dn + de * de;
    ++n;
  }
  ASSERT_GT(n, 150);
  // The actual 2-D scatter matches what hAcc claims (random walk included, loosely).
  EXPECT_NEAR(std::sqrt(sum_sq / n), std::sqrt(2.0) * 1.5, 1.5);
}

TEST(GpsTwin, DeterministicPerSeed) {
  auto run_once = [](std::uint64_t seed) {
    SerialWorld world = nmea_world();
    world.truth.position_ned_m = sim::Vector3(0, 0, 0);
    RecordingSink sink;
    shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, seed, &sink);
    gps.set_output(&sink);
    run(gps, world, sink, 0.0, 20.0);
    std::string all;
    for (const auto& w : sink.writes) all += w.text;
    return all;
  };
  EXPECT_EQ(run_once(3), run_once(3));
  EXPECT_NE(run_once(3), run_once(4));
}

TEST(GpsTwin, CaptureRequestsAreAcceptedAndNeverAnswered) {
  // Sections A and B: DUNE's nine PUBX,40 lines in one write, at activation and on restarts.
  std::vector<CaptureLine> requests;
  for (const auto& r : load_capture("gps"))
    if (r.from_driver) requests.push_back(r);
  ASSERT_EQ(requests.size(), 5u);
  std::sort(requests.begin(), requests.end(), [](const auto& a, const auto& b) { return a.t_rel_s < b.t_rel_s; });
  for (const auto& r : requests) {
    EXPECT_EQ(lines_of(r.text).size(), 9u);
    EXPECT_EQ(r.text.size(), 233u);
  }
  for (bool bytewise : {false, true}) {
    SCOPED_TRACE(bytewise ? "one byte per call" : "whole writes");
    SerialWorld world = nmea_world();
    world.truth.position_ned_m = sim::Vector3(0, 0, 0);
    RecordingSink sink, reference_sink;
    shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &sink);
    gps.set_output(&sink);
    shim::NmeaGpsTwin reference(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1,
                                &reference_sink);
    reference.set_output(&reference_sink);
    std::size_t next = 0;
    for (long k = 0; k < 4500; ++k) {
      const double t = static_cast<double>(k) * 0.01;
      while (next < requests.size() && requests[next].t_rel_s < t + 0.01) {
        if (bytewise)
          send_bytewise(gps, world, requests[next].text, t);
        else
          send(gps, world, requests[next].text, t);
        ++next;
      }
      shim::DeviceWorld w = world.view();
      advance(gps, sink, t, 0.01, w);
      advance(reference, reference_sink, t, 0.01, w);
    }
    EXPECT_EQ(gps.counters().requests, 45u);
    EXPECT_EQ(gps.counters().bad_requests, 0u);
    ASSERT_EQ(sink.writes.size(), reference_sink.writes.size());
    for (std::size_t i = 0; i < sink.writes.size(); ++i) EXPECT_EQ(sink.writes[i].text, reference_sink.writes[i].text);
    // Section C's steady state: VTG, ZDA, PUBX,00 every second, never 4 s without PUBX.
    const auto pubx = sink.with_address("PUBX");
    ASSERT_GE(pubx.size(), 44u);
    for (std::size_t i = 1; i < pubx.size(); ++i) EXPECT_LE(pubx[i].t_s - pubx[i - 1].t_s, 1.0 + 1e-9);
    expect_all_well_formed(sink);
  }
}

TEST(GpsTwin, RateCommandsHonouredOnlyWhenAskedFor) {
  const std::string capture_block = load_capture("gps").at(0).text;  // 1s in the USART1 column
  std::string usb_block;  // the spec's start-up lines: 1s in the USB column
  for (const char* id : {"VTG", "ZDA", "00"}) usb_block += fmt::format("$PUBX,40,{},0,0,0,1,0,0\r\n", id);
  for (const char* id : {"GLL", "GSA", "GSV", "RMC", "GGA", "GLL"}) usb_block += fmt::format("$PUBX,40,{},0,0,0,0,0,0\r\n", id);

  auto run_with = [](const shim::NmeaGpsParams& params, const std::string& block) {
    SerialWorld world = nmea_world();
    RecordingSink sink;
    shim::NmeaGpsTwin gps(params, lauv_4fin().sensors.gps, world.environment, 1, &sink);
    gps.set_output(&sink);
    run(gps, world, sink, 0.0, 3.0);
    send(gps, world, block, 3.0);
    sink.clear();
    run(gps, world, sink, 3.0, 6.0);
    return sink;
  };
  shim::NmeaGpsParams honour;
  honour.honour_rate_commands = true;
  honour.rate_port = 3;  // USB
  {
    // Before any command a receiver with factory settings sends VTG only (of the three).
    SerialWorld world = nmea_world();
    RecordingSink sink;
    shim::NmeaGpsTwin gps(honour, lauv_4fin().sensors.gps, world.environment, 1, &sink);
    gps.set_output(&sink);
    run(gps, world, sink, 0.0, 3.0);
    EXPECT_EQ(sink.with_address("GPVTG").size(), 2u);
    EXPECT_TRUE(sink.with_address("PUBX").empty());
  }
  EXPECT_EQ(run_with(honour, usb_block).writes.size(), 9u);     // all three on
  EXPECT_EQ(run_with(honour, capture_block).writes.size(), 0u);  // USB column all 0: everything off
  honour.rate_port = 1;                                          // USART1, as gps-lc2m.ini
  EXPECT_EQ(run_with(honour, capture_block).writes.size(), 9u);
  // The default ignores the rates: both blocks leave the three sentences on.
  EXPECT_EQ(run_with(shim::NmeaGpsParams{}, capture_block).writes.size(), 9u);
  EXPECT_EQ(run_with(shim::NmeaGpsParams{}, usb_block).writes.size(), 9u);
}

TEST(GpsTwin, PowerCycleIsAColdStart) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 0);
  RecordingSink sink;
  shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &sink);
  gps.set_output(&sink);
  run(gps, world, sink, 0.0, 20.0);
  EXPECT_TRUE(gps.has_fix());
  sink.clear();
  gps.reset(20.0);
  run(gps, world, sink, 20.0, 30.0);
  const auto pubx = sink.with_address("PUBX");
  ASSERT_EQ(pubx.size(), 9u);  // booting until 21 s
  EXPECT_NEAR(pubx[0].t_s, 21.05, 1e-9);
  for (const auto& w : pubx) EXPECT_EQ(fields_of(w).at(8), w.t_s > 23.0 ? "G3" : "NF") << w.t_s;
  EXPECT_TRUE(sink.has_event("reset"));
}

TEST(GpsTwin, PortReopenAndBaudChangeDoNotDisturbTheStream) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &sink);
  gps.set_output(&sink);
  run(gps, world, sink, 0.0, 5.0);
  gps.on_port_reopened(5.0);
  gps.on_baud_changed(57600, 5.0);
  run(gps, world, sink, 5.0, 10.0);
  EXPECT_EQ(sink.with_address("PUBX").size(), 9u);
  EXPECT_EQ(gps.default_baud(), 19200);
}

}  // namespace
}  // namespace lauv::test::nmea_twins

namespace lauv::test::nmea_twins {
namespace {

TEST(GpsTwin, LineNoiseOnTheInputNeverChangesTheOutput) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 0);
  RecordingSink sink, reference_sink;
  shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &sink);
  gps.set_output(&sink);
  shim::NmeaGpsTwin reference(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &reference_sink);
  reference.set_output(&reference_sink);
  sim::Random noise(7);
  for (long k = 0; k < 3000; ++k) {
    const double t = static_cast<double>(k) * 0.01;
    if (k % 7 == 0) {
      std::string junk;
      for (int i = 0; i < 30; ++i) junk.push_back(static_cast<char>(noise.next_u64() & 0xFF));
      if (k % 21 == 0) junk += "\r\n$PUBX,40,VTG,0,0,0,1,0,0\r\n";
      send(gps, world, junk, t);
    }
    shim::DeviceWorld w = world.view();
    advance(gps, sink, t, 0.01, w);
    advance(reference, reference_sink, t, 0.01, w);
  }
  ASSERT_EQ(sink.writes.size(), reference_sink.writes.size());
  for (std::size_t i = 0; i < sink.writes.size(); ++i) EXPECT_EQ(sink.writes[i].text, reference_sink.writes[i].text);
  EXPECT_GT(gps.counters().discarded_bytes, 5000u);
  EXPECT_GT(gps.counters().requests, 100u);
  expect_all_well_formed(sink);
}

struct DeclaredGpsParams {
  std::vector<std::string> keys;
  bool defaults_in_range = true;
  void number(const char* key, double& value, double min, double max, const char*, const char*) {
    keys.emplace_back(key);
    defaults_in_range = defaults_in_range && value >= min && value <= max;
  }
  void flag(const char* key, bool&, const char*) { keys.emplace_back(key); }
};

TEST(GpsTwin, ParamsDeclaredOnceWithDefaultsInRange) {
  shim::NmeaGpsParams params;
  DeclaredGpsParams declared;
  params.visit(declared);
  EXPECT_TRUE(declared.defaults_in_range);
  std::sort(declared.keys.begin(), declared.keys.end());
  EXPECT_EQ(std::adjacent_find(declared.keys.begin(), declared.keys.end()), declared.keys.end());
  EXPECT_NE(std::find(declared.keys.begin(), declared.keys.end(), "utc_at_t0_s"), declared.keys.end());
  EXPECT_EQ(params.utc_at_t0_s, 1797120000.0);
}

}  // namespace
}  // namespace lauv::test::nmea_twins
