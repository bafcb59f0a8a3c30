// nmea-gps.md test vectors: the epoch with a fix and the epoch without one, byte for byte,
// both from the sentence formatters and end to end from the twin (truth -> GpsModel ->
// sentences); the PUBX,40 commands with and without checksum; the lines DUNE ignores.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "nmea_gps_twin.h"
#include "nmea_twin_harness.h"

namespace lauv::test::nmea_twins {
namespace {

const char* const kFixVtg = "$GPVTG,45.00,T,,M,3.888,N,7.200,K,A*02\r\n";
const char* const kFixZda = "$GPZDA,123456.00,21,08,2026,00,00*6C\r\n";
const char* const kFixPubx =
    "$PUBX,00,123456.00,4111.123400,N,00842.567800,W,52.300,G3,2.5,3.1,7.200,45.00,-0.010,,0.95,1.40,0.80,9,0,0*57\r\n";
const char* const kNoFixVtg = "$GPVTG,,T,,M,,N,,K,N*2C\r\n";
const char* const kNoFixZda = "$GPZDA,000012.00,06,01,1980,00,00*62\r\n";
const char* const kNoFixPubx =
    "$PUBX,00,000012.00,0000.00000,N,00000.00000,E,0.000,NF,5303302,3750001,0.000,0.00,0.000,,99.99,99.99,99.99,0,0,0*"
    "2B\r\n";

constexpr double kVectorLatitudeDeg = 41.0 + 11.1234 / 60.0;
constexpr double kVectorLongitudeDeg = -(8.0 + 42.5678 / 60.0);
constexpr double kVectorUtc = 1787315696.0;  // 2026-08-21T12:34:56Z

shim::GpsEpochReport vector_fix_epoch() {
  shim::GpsEpochReport e;
  e.utc_s = kVectorUtc;
  e.has_fix = true;
  e.latitude_deg = kVectorLatitudeDeg;
  e.longitude_deg = kVectorLongitudeDeg;
  e.height_m = 52.3;
  e.horizontal_accuracy_m = 2.5;
  e.vertical_accuracy_m = 3.1;
  e.speed_over_ground_m_s = 2.0;
  e.course_over_ground_rad = std::numbers::pi / 4;
  e.vertical_velocity_down_m_s = -0.010;
  e.hdop = 0.95;
  e.vdop = 1.40;
  e.tdop = 0.80;
  e.satellites = 9;
  return e;
}

TEST(GpsVectors, EpochWithFixFromTheFormatters) {
  const shim::GpsEpochReport e = vector_fix_epoch();
  EXPECT_EQ(nmea::sentence(shim::gpvtg_body(e)), kFixVtg);
  EXPECT_EQ(nmea::sentence(shim::gpzda_body(e)), kFixZda);
  EXPECT_EQ(nmea::sentence(shim::pubx00_body(e)), kFixPubx);
}

TEST(GpsVectors, EpochWithoutFixFromTheFormatters) {
  shim::GpsEpochReport e;
  e.utc_s = shim::NmeaGpsTwin::kGpsEpochUnix_s + 12.0;
  EXPECT_EQ(nmea::sentence(shim::gpvtg_body(e)), kNoFixVtg);
  EXPECT_EQ(nmea::sentence(shim::gpzda_body(e)), kNoFixZda);
  EXPECT_EQ(nmea::sentence(shim::pubx00_body(e)), kNoFixPubx);
}

TEST(GpsVectors, CoordinateFormatting) {
  EXPECT_EQ(shim::nmea_latitude(kVectorLatitudeDeg, 6), "4111.123400,N");
  EXPECT_EQ(shim::nmea_longitude(kVectorLongitudeDeg, 6), "00842.567800,W");
  EXPECT_EQ(shim::nmea_latitude(-(47.0 + 17.11321 / 60.0), 6), "4717.113210,S");
  EXPECT_EQ(shim::nmea_longitude(8.0 + 33.915187 / 60.0, 6), "00833.915187,E");
  EXPECT_EQ(shim::nmea_longitude(-179.9999999999, 6), "18000.000000,W");  // no "60" minutes
  EXPECT_EQ(shim::nmea_latitude(0.0, 5), "0000.00000,N");
  EXPECT_EQ(shim::nmea_longitude(-1e-12, 5), "00000.00000,E");  // no "-0" hemisphere
}

// The spec's fix epoch, end to end: the vehicle floats at the origin (the vector's position),
// heading 45 deg at 2 m/s, rising 1 cm/s; noise-free receiver with the vector's accuracy and DOPs.
TEST(GpsVectors, EpochWithFixFromTheTwin) {
  SerialWorld world = nmea_world();
  world.environment.origin_latitude_deg = kVectorLatitudeDeg;
  world.environment.origin_longitude_deg = kVectorLongitudeDeg;
  world.truth.position_ned_m = sim::Vector3(0, 0, 0);
  world.truth.velocity_over_ground_ned_m_s = sim::Vector3(std::sqrt(2.0), std::sqrt(2.0), -0.010);
  sim::GpsParams sensor;
  sensor.antenna_position_m = sim::Vector3::Zero();
  sensor.max_fix_depth_m = 0.0;
  sensor.reacquire_time_s = 3.0;
  sensor.satellites = 9;
  sensor.hdop = 0.95;
  shim::NmeaGpsParams params;
  params.sea_surface_height_m = 52.3;
  params.min_horizontal_accuracy_m = 2.5;
  params.vertical_per_horizontal_accuracy = 3.1 / 2.5;
  params.vdop_per_hdop = 1.40 / 0.95;
  params.tdop_per_hdop = 0.80 / 0.95;
  params.utc_at_t0_s = kVectorUtc - 5.0;  // the epoch at t = 5 s is 12:34:56
  RecordingSink sink;
  shim::NmeaGpsTwin gps(params, sensor, world.environment, 1, &sink);
  gps.set_output(&sink);
  run(gps, world, sink, 0.0, 5.5);
  const auto epoch = sink.between(5.0, 5.5);
  ASSERT_EQ(epoch.size(), 3u);
  EXPECT_EQ(epoch[0].text, kFixVtg);
  EXPECT_EQ(epoch[1].text, kFixZda);
  EXPECT_EQ(epoch[2].text, kFixPubx);
  EXPECT_TRUE(gps.has_fix());
}

// The spec's no-fix epoch, end to end: submerged, a cold receiver 12 s after power-on that
// does not know the time yet (the u-blox 1980-01-06 form).
TEST(GpsVectors, EpochWithoutFixFromTheTwin) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 5);
  shim::NmeaGpsParams params;
  params.gps_epoch_time_before_first_fix = true;
  RecordingSink sink;
  shim::NmeaGpsTwin gps(params, lauv_4fin().sensors.gps, world.environment, 1, &sink);
  gps.set_output(&sink);
  run(gps, world, sink, 0.0, 12.5);
  const auto epoch = sink.between(12.0, 12.5);
  ASSERT_EQ(epoch.size(), 3u);
  EXPECT_EQ(epoch[0].text, kNoFixVtg);
  EXPECT_EQ(epoch[1].text, kNoFixZda);
  EXPECT_EQ(epoch[2].text, kNoFixPubx);
  EXPECT_FALSE(gps.has_fix());
}

TEST(GpsVectors, Pubx40CommandsWithAndWithoutChecksumAcceptedNeverAnswered) {
  const char* const with_checksum[] = {
      "$PUBX,40,VTG,0,0,0,1,0,0*5F", "$PUBX,40,ZDA,0,0,0,1,0,0*45", "$PUBX,40,00,0,0,0,1,0,0*1A",
      "$PUBX,40,GLL,0,0,0,0,0,0*5C", "$PUBX,40,GSA,0,0,0,0,0,0*4E", "$PUBX,40,GSV,0,0,0,0,0,0*59",
      "$PUBX,40,RMC,0,0,0,0,0,0*47", "$PUBX,40,GGA,0,0,0,0,0,0*5A", "$PUBX,40,GLL,0,0,0,0,0,0*5C"};
  for (bool checksum : {true, false}) {
    SCOPED_TRACE(checksum ? "with checksum" : "without checksum");
    SerialWorld world = nmea_world();
    RecordingSink sink, reference_sink;
    shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &sink);
    gps.set_output(&sink);
    shim::NmeaGpsTwin reference(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1,
                                &reference_sink);
    reference.set_output(&reference_sink);
    std::string block;
    for (const char* line : with_checksum) {
      std::string l(line);
      if (!checksum) l = l.substr(0, l.size() - 3);
      block += l + "\r\n";
    }
    send(gps, world, block, 1.5);  // back to back, as DUNE writes them
    run(gps, world, sink, 0.0, 5.0);
    run(reference, world, reference_sink, 0.0, 5.0);
    EXPECT_EQ(gps.counters().requests, 9u);
    EXPECT_EQ(gps.counters().bad_requests, 0u);
    // No reply: the output is exactly that of a receiver that got nothing.
    ASSERT_EQ(sink.writes.size(), reference_sink.writes.size());
    for (std::size_t i = 0; i < sink.writes.size(); ++i) EXPECT_EQ(sink.writes[i].text, reference_sink.writes[i].text);
  }
}

TEST(GpsVectors, IgnoredLinesChangeNothing) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::NmeaGpsTwin gps(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 1, &sink);
  gps.set_output(&sink);
  send(gps, world,
       "$GNVTG,45.00,T,,M,3.888,N,7.200,K,A*1C\r\n"      // wrong talker (and not for a receiver)
       "$PUBX,40,VTG,0,0,0,1,0,0*5E\r\n"                 // bad checksum: dropped silently
       "\xb5\x62\x06\x01\x03\x01\xf0\x05\x01\xff\x19",  // UBX-like binary
       0.5);
  run(gps, world, sink, 0.0, 3.0);
  EXPECT_EQ(gps.counters().requests, 0u);
  EXPECT_EQ(gps.counters().bad_requests, 1u);
  EXPECT_GT(gps.counters().discarded_bytes, 0u);
  EXPECT_EQ(sink.writes.size(), 6u);  // two epochs, nothing else
  expect_all_well_formed(sink);
}

}  // namespace
}  // namespace lauv::test::nmea_twins
