// micromodem-lbl.md test vectors 1-17, request bytes in -> the twin's exact reply bytes out,
// at the times the spec allows.
#include <cstring>
#include <numbers>

#include <gtest/gtest.h>

#include "micromodem_twin.h"
#include "nmea_twin_harness.h"

namespace lauv::test::nmea_twins {
namespace {

constexpr double kMidnight = 1797120000.0;  // 2026-12-13T00:00:00Z

shim::MicroModemParams exact_params() {
  shim::MicroModemParams p;
  p.timing_noise_s = 0.0;  // exact travel times for the byte-exact vectors
  return p;
}

// Vehicle at (0, 0, 5); benthos1 (id 0, 25 kHz) 450 m north, benthos2 (id 1, 27 kHz) 675 m east,
// manta-rugged (id 2, modem address 3) 300 m south.
// What the modem wrote apart from its $CAREV heartbeats.
std::vector<Written> replies(const RecordingSink& sink) {
  std::vector<Written> out;
  for (const auto& w : sink.writes)
    if (w.text.rfind("$CAREV,", 0) != 0) out.push_back(w);
  return out;
}

void place_beacons(SerialWorld& world) {
  world.truth.position_ned_m = sim::Vector3(0, 0, 5);
  world.environment.sound_speed_m_s = 1500.0;
  world.environment.lbl_beacons = {{0, sim::Vector3(450, 0, 5)}, {1, sim::Vector3(0, 675, 5)},
                                   {2, sim::Vector3(-300, 0, 5)}};
}

TEST(UmodemVectors, ConfigurationEchoes_1_2_3) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 1.0);
  sink.clear();
  const std::pair<const char*, const char*> vectors[] = {{"$CCCFG,SRC,1*31", "$CACFG,SRC,1*33"},
                                                         {"$CCCFG,NRV,0*38", "$CACFG,NRV,0*3A"},
                                                         {"$CCCFG,CTO,10*1B", "$CACFG,CTO,10*19"},
                                                         {"$CCCFG,TAT,20*01", "$CACFG,TAT,20*03"},
                                                         {"$CCCFG,XST,0*2D", "$CACFG,XST,0*2F"}};
  double t = 1.0;
  for (const auto& [request, reply] : vectors) {
    SCOPED_TRACE(request);
    sink.clear();
    send(modem, world, std::string(request) + "\r\n", t);
    run(modem, world, sink, t, t + 4.0);  // DUNE's fixed 4 s listening window
    const auto cfg = sink.with_address("CACFG");
    ASSERT_EQ(cfg.size(), 1u);
    EXPECT_EQ(cfg[0].text, std::string(reply) + "\r\n");
    EXPECT_NEAR(cfg[0].t_s, t + 0.02, 1e-9);  // "well under 100 ms"
    t += 4.0;
  }
  EXPECT_EQ(modem.address(), 1);
  EXPECT_EQ(modem.nvram().at("TAT"), 20);
  EXPECT_EQ(modem.nvram().at("CTO"), 10);
  EXPECT_EQ(modem.counters().requests, 5u);
  EXPECT_EQ(modem.counters().bad_requests, 0u);
  expect_all_well_formed(sink);
}

TEST(UmodemVectors, NarrowBandPing_4_5_6_7) {
  SerialWorld world = nmea_world();
  place_beacons(world);
  RecordingSink sink;
  shim::MicroModemParams params = exact_params();
  // Puts the first ping at 10:15:30.25 on the modem clock, as in vector 6.
  params.utc_at_t0_s = kMidnight + 10 * 3600 + 15 * 60 + 30.25 - 100.0;
  shim::MicroModemTwin modem(params, 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 100.0);
  sink.clear();

  send(modem, world, "$CCPNT,26000,5,5,2000,25000,27000,0,0,1\r\n", 100.0);  // vector 4
  run(modem, world, sink, 100.0, 102.5);                                     // DUNE listens 2.5 s
  const auto pnt = sink.with_address("SNPNT");
  ASSERT_EQ(pnt.size(), 1u);
  EXPECT_EQ(pnt[0].text, "$SNPNT,26000,5,5,2000,25000,27000,0,0,1*7E\r\n");  // vector 5
  EXPECT_LE(pnt[0].t_s - 100.0, 0.1);
  const auto tta = sink.with_address("SNTTA");
  ASSERT_EQ(tta.size(), 1u);
  EXPECT_EQ(tta[0].text, "$SNTTA,0.3000,0.4500,,,101530.25*5D\r\n");  // vector 6: 450 m and 675 m
  EXPECT_GE(tta[0].t_s - 100.0, 2.0);
  EXPECT_LE(tta[0].t_s - 100.0, 2.3);

  // Vector 7: benthos1 no longer answers (out of reach); only channel B has a time.
  world.environment.lbl_beacons[0].position_ned_m = sim::Vector3(5000, 0, 5);
  sink.clear();
  send(modem, world, "$CCPNT,26000,5,5,2000,25000,27000,0,0,1\r\n", 103.5);
  run(modem, world, sink, 103.5, 106.0);
  const auto tta2 = sink.with_address("SNTTA");
  ASSERT_EQ(tta2.size(), 1u);
  EXPECT_EQ(tta2[0].text, "$SNTTA,,0.4500,,,101533.75*46\r\n");
  expect_all_well_formed(sink);
}

TEST(UmodemVectors, ModemPing_8_9) {
  SerialWorld world = nmea_world();
  place_beacons(world);
  RecordingSink sink;
  shim::MicroModemParams params = exact_params();
  params.beacon_modem_address[2] = 3;  // manta-rugged
  shim::MicroModemTwin modem(params, 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 10.0);
  sink.clear();
  send(modem, world, "$CCMPC,1,3\r\n", 10.0);  // vector 8 (DUNE sends it without checksum)
  run(modem, world, sink, 10.0, 15.0);         // DUNE listens 5 s
  const auto r = replies(sink);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].text, "$CAMPC,1,3*5E\r\n");
  EXPECT_EQ(r[1].text, "$CAMPR,3,1,0.2000*7F\r\n");  // 300 m
  EXPECT_NEAR(r[1].t_s, 10.0 + 2 * 300.0 / 1500.0 + 0.020, 1e-9);
  EXPECT_LT(r[0].t_s, r[1].t_s);
}

TEST(UmodemVectors, Heartbeat_10) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemParams params = exact_params();
  // First AUV heartbeat: boot (0.5 s) + one period (5 s) = 5.5 s, at 10:15:00 on the modem clock.
  params.utc_at_t0_s = kMidnight + 10 * 3600 + 15 * 60 - 5.5;
  shim::MicroModemTwin modem(params, 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 6.0);
  const auto rev = sink.with_address("CAREV");
  ASSERT_EQ(rev.size(), 2u);
  EXPECT_EQ(rev[0].text, nmea::sentence("CAREV,101455,INIT,0.93.0.30"));  // after power-on (0.5 s)
  EXPECT_NEAR(rev[0].t_s, 0.5, 1e-9);
  EXPECT_EQ(rev[1].text, "$CAREV,101500,AUV,0.93.0.30*0F\r\n");
  EXPECT_NEAR(rev[1].t_s, 5.5, 1e-9);
}

TEST(UmodemVectors, RangeReportMiniPacket_11_12) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 20.0);
  sink.clear();
  send(modem, world, "$CCMUC,1,15,11C2*33\r\n", 20.0);
  run(modem, world, sink, 20.0, 21.4);  // DUNE listens 1.4 s and wants all three
  const auto r = replies(sink);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].text, "$CAMUC,1,15,11C2*31\r\n");
  EXPECT_EQ(r[1].text, "$CATXP,2*40\r\n");
  EXPECT_EQ(r[2].text, "$CATXF,2*56\r\n");
  EXPECT_LT(r[0].t_s, r[1].t_s);
  EXPECT_LT(r[1].t_s, r[2].t_s);
  EXPECT_LT(r[2].t_s, 21.4);
}

TEST(UmodemVectors, AcousticAbortAndItsAcknowledgement_13_14) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 30.0);
  sink.clear();
  modem.hear_minipacket(3, 1, 0x000A, 30.0);  // the ship sends an abort
  run(modem, world, sink, 30.0, 31.0);
  ASSERT_EQ(replies(sink).size(), 1u);
  EXPECT_EQ(replies(sink)[0].text, "$CAMUA,3,1,000A*04\r\n");  // vector 13
  EXPECT_NEAR(replies(sink)[0].t_s, 30.0, 1e-9);

  sink.clear();
  send(modem, world, "$CCMUC,1,3,000b\r\n", 31.0);  // vector 14: DUNE's lower-case acknowledgement
  run(modem, world, sink, 31.0, 32.4);
  const auto r = replies(sink);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].text, "$CAMUC,1,3,000B*05\r\n");
  EXPECT_EQ(r[1].text, "$CATXP,2*40\r\n");
  EXPECT_EQ(r[2].text, "$CATXF,2*56\r\n");
}

TEST(UmodemVectors, FullPositionReport_15) {
  const std::string frame_hex = "012F04383F5A981BBE059D006600C201A3022A505A0000000000000000000000";
  // The frame itself decodes to what the spec says (lat 41.185, lon -8.706, depth 5, ...).
  std::vector<std::uint8_t> b;
  for (std::size_t i = 0; i < frame_hex.size(); i += 2) b.push_back(static_cast<std::uint8_t>(std::stoul(frame_hex.substr(i, 2), nullptr, 16)));
  ASSERT_EQ(b.size(), 32u);
  float lat = 0, lon = 0;
  std::memcpy(&lat, &b[1], 4);
  std::memcpy(&lon, &b[5], 4);
  EXPECT_NEAR(lat * 180.0 / std::numbers::pi, 41.185, 1e-5);
  EXPECT_NEAR(lon * 180.0 / std::numbers::pi, -8.706, 1e-5);
  EXPECT_EQ(b[9], 5);
  EXPECT_EQ(b[10] | b[11] << 8, 157);
  EXPECT_EQ(b[12] | b[13] << 8, 102);
  EXPECT_EQ(b[14] | b[15] << 8, 450);
  EXPECT_EQ(b[16] | b[17] << 8, 675);
  EXPECT_EQ(b[18], 42);
  EXPECT_EQ(b[19], 80);
  EXPECT_EQ(b[20], 90);

  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 40.0);
  sink.clear();
  send(modem, world, "$CCTXD,1,0,0," + frame_hex + "\r\n$CCCYC,0,1,0,0,0,1\r\n", 40.0);
  run(modem, world, sink, 40.0, 47.0);  // DUNE does not read for 7 s
  ASSERT_EQ(replies(sink).size(), 4u);
  EXPECT_EQ(sink.with_address("CATXD").at(0).text, nmea::sentence("CATXD,1,0,0,32"));
  EXPECT_EQ(sink.with_address("CACYC").at(0).text, nmea::sentence("CACYC,0,1,0,0,0,1"));
  EXPECT_EQ(sink.with_address("CATXP").at(0).text, nmea::sentence("CATXP,32"));
  EXPECT_EQ(sink.with_address("CATXF").at(0).text, nmea::sentence("CATXF,32"));
  EXPECT_LT(sink.with_address("CATXP").at(0).t_s, sink.with_address("CATXF").at(0).t_s);
  EXPECT_EQ(modem.counters().requests, 2u);
  EXPECT_TRUE(sink.has_event("data_frame_sent"));
  expect_all_well_formed(sink);
}

TEST(UmodemVectors, BadChecksumAnsweredWithCaerr_16_17) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemParams params = exact_params();
  params.utc_at_t0_s = kMidnight + 10 * 3600 + 15 * 60 + 1 - 50.0;  // 10:15:01 at t = 50
  shim::MicroModemTwin modem(params, 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 50.0);
  sink.clear();
  send(modem, world, "$CCCFG,SRC,1*32\r\n", 50.0);
  run(modem, world, sink, 50.0, 50.5);
  ASSERT_EQ(replies(sink).size(), 1u);
  EXPECT_EQ(replies(sink)[0].text, "$CAERR,101501,NMEA,3,Bad checksum*1D\r\n");  // vector 16
  EXPECT_EQ(modem.counters().bad_requests, 1u);
  EXPECT_EQ(modem.counters().requests, 0u);
  EXPECT_EQ(modem.address(), 1);  // the bad command changed nothing
  // Vector 17 ($CACFG,SRC,1*34) is the fault DUNE dies on: the twin's lines always check out.
  EXPECT_EQ(nmea::parse_line("$CACFG,SRC,1*34").status, nmea::LineStatus::kBadChecksum);
  expect_all_well_formed(sink);
}

}  // namespace
}  // namespace lauv::test::nmea_twins
