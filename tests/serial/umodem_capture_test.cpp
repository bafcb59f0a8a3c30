// The driver's requests in captures/umodem.txt, replayed into the twin at their capture
// times: every request gets the reply the spec demands (the capture's stand-in replies are
// not authoritative; where they differ, e.g. $SNTTA 1 s after $CCPNT, the spec wins).
#include <gtest/gtest.h>

#include "micromodem_twin.h"
#include "nmea_twin_harness.h"

namespace lauv::test::nmea_twins {
namespace {

// Replays the driver's records of the given sections into the twin, as the bridge would:
// each record is delivered in the step its capture time falls in.
void replay(shim::MicroModemTwin& modem, SerialWorld& world, RecordingSink& sink,
            const std::vector<CaptureLine>& records, double t_end, double dt = 0.01) {
  std::size_t next = 0;
  const long steps = std::lround(t_end / dt);
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    while (next < records.size() && records[next].t_rel_s < t + dt) {
      send(modem, world, records[next].text, t);
      ++next;
    }
    world.truth.time_s = t;
    shim::DeviceWorld w = world.view();
    advance(modem, sink, t, dt, w);
  }
}

std::vector<CaptureLine> driver_records(char section) {
  std::vector<CaptureLine> out;
  for (const auto& r : load_capture("umodem"))
    if (r.section == section && r.from_driver) out.push_back(r);
  return out;
}

std::string expected_cfg_echo(const std::string& request_line) {
  // $CCCFG,NAME,value*HH -> $CACFG,NAME,value*HH'
  const nmea::Line l = nmea::parse_line(request_line);
  return nmea::sentence("CACFG," + l.fields[1] + "," + l.fields[2]);
}

TEST(UmodemCapture, FileHasTheExpectedSections) {
  const auto records = load_capture("umodem");
  ASSERT_FALSE(records.empty());
  EXPECT_EQ(driver_records('A').size(), 9u);
  EXPECT_EQ(driver_records('B').size(), 5u);
  EXPECT_EQ(driver_records('C').size(), 0u);  // no modem traffic during the "go" plan
  EXPECT_EQ(driver_records('D').size(), 2u);
}

TEST(UmodemCapture, SectionB_StartupHandshakeEveryCfgEchoedWithin4s) {
  const auto requests = driver_records('B');
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(shim::MicroModemParams{}, 1, &sink);
  modem.set_output(&sink);
  replay(modem, world, sink, requests, 25.0);
  const auto echoes = sink.with_address("CACFG");
  ASSERT_EQ(echoes.size(), requests.size());
  const char* names[] = {"SRC", "NRV", "CTO", "TAT", "XST"};  // DUNE's order
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const std::string request = lines_of(requests[i].text).at(0);
    SCOPED_TRACE(request);
    EXPECT_NE(request.find(names[i]), std::string::npos);
    EXPECT_EQ(echoes[i].text, expected_cfg_echo(request));
    EXPECT_GT(echoes[i].t_s, requests[i].t_rel_s - 0.01);
    EXPECT_LT(echoes[i].t_s, requests[i].t_rel_s + 0.1);
  }
  // Spec and capture agree on these five echoes byte for byte.
  const auto all = load_capture("umodem");
  std::size_t matched = 0;
  for (const auto& r : all)
    if (r.section == 'B' && !r.from_driver && r.text.rfind("$CACFG", 0) == 0) {
      EXPECT_EQ(r.text, echoes.at(matched).text);
      ++matched;
    }
  EXPECT_EQ(matched, 5u);
  // Heartbeats keep the idle link alive: never 15 s without a line.
  double last = 0.0;
  for (const auto& w : sink.writes) {
    EXPECT_LT(w.t_s - last, 15.0);
    last = w.t_s;
  }
  EXPECT_EQ(modem.address(), 1);
  EXPECT_EQ(modem.nvram().at("TAT"), 20);
  EXPECT_EQ(modem.counters().bad_requests, 0u);
  expect_all_well_formed(sink);
}

TEST(UmodemCapture, SectionA_RepeatedSrcEachAnswered) {
  const auto requests = driver_records('A');
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(shim::MicroModemParams{}, 1, &sink);
  modem.set_output(&sink);
  replay(modem, world, sink, requests, 45.0);
  const auto echoes = sink.with_address("CACFG");
  ASSERT_EQ(echoes.size(), requests.size());
  for (std::size_t i = 0; i < echoes.size(); ++i) {
    EXPECT_EQ(echoes[i].text, "$CACFG,SRC,1*33\r\n");
    EXPECT_NEAR(echoes[i].t_s, requests[i].t_rel_s, 0.1);
  }
  expect_all_well_formed(sink);
}

TEST(UmodemCapture, SectionD_NarrowBandPingsGetSnpntAtOnceAndSnttaAfterTheWindow) {
  const auto requests = driver_records('D');
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 2);
  // Beacons at the ranges the stand-in reported (0.0755 s, 0.0935 s at 1500 m/s), on the
  // channels the driver asks for: 27 kHz = world beacon 1, 28 kHz = world beacon 2.
  world.environment.lbl_beacons = {{1, sim::Vector3(113.25, 0, 2)}, {2, sim::Vector3(0, -140.25, 2)}};
  RecordingSink sink;
  shim::MicroModemParams params;
  params.timing_noise_s = 0.0;
  shim::MicroModemTwin modem(params, 1, &sink);
  modem.set_output(&sink);
  replay(modem, world, sink, requests, 75.0);
  const auto pnt = sink.with_address("SNPNT");
  const auto tta = sink.with_address("SNTTA");
  ASSERT_EQ(pnt.size(), requests.size());
  ASSERT_EQ(tta.size(), requests.size());
  for (std::size_t i = 0; i < requests.size(); ++i) {
    SCOPED_TRACE(requests[i].text);
    // The capture's $SNPNT (...*73) is the spec's echo form.
    EXPECT_EQ(pnt[i].text, "$SNPNT,26000,5,5,2000,27000,28000,0,0,1*73\r\n");
    EXPECT_LT(pnt[i].t_s - requests[i].t_rel_s, 0.1);
    // After the listening window (2.0-2.3 s, unlike the stand-in's 1 s), inside DUNE's 2.5 s.
    EXPECT_GE(tta[i].t_s - requests[i].t_rel_s, 2.0 - 0.01);
    EXPECT_LE(tta[i].t_s - requests[i].t_rel_s, 2.3);
    const nmea::Line l = nmea::parse_line(tta[i].text.substr(0, tta[i].text.size() - 2));
    ASSERT_EQ(l.fields.size(), 6u);
    EXPECT_EQ(l.fields[1], "0.0755");
    EXPECT_EQ(l.fields[2], "0.0935");
    EXPECT_EQ(l.fields[3], "");
    EXPECT_EQ(l.fields[4], "");
  }
  expect_all_well_formed(sink);
}

TEST(UmodemCapture, WholeFileBytewiseGivesTheSameReplies) {
  std::vector<CaptureLine> requests;
  for (const auto& r : load_capture("umodem"))
    if (r.from_driver && r.section == 'B') requests.push_back(r);
  SerialWorld world = nmea_world();
  RecordingSink whole_sink, bytewise_sink;
  shim::MicroModemTwin whole(shim::MicroModemParams{}, 1, &whole_sink);
  whole.set_output(&whole_sink);
  shim::MicroModemTwin bytewise(shim::MicroModemParams{}, 1, &bytewise_sink);
  bytewise.set_output(&bytewise_sink);
  replay(whole, world, whole_sink, requests, 20.0);
  // The same requests, one byte per call.
  std::size_t next = 0;
  for (long k = 0; k < 2000; ++k) {
    const double t = static_cast<double>(k) * 0.01;
    while (next < requests.size() && requests[next].t_rel_s < t + 0.01) send_bytewise(bytewise, world, requests[next++].text, t);
    shim::DeviceWorld w = world.view();
    advance(bytewise, bytewise_sink, t, 0.01, w);
  }
  ASSERT_EQ(whole_sink.writes.size(), bytewise_sink.writes.size());
  for (std::size_t i = 0; i < whole_sink.writes.size(); ++i) {
    EXPECT_EQ(whole_sink.writes[i].text, bytewise_sink.writes[i].text);
    EXPECT_DOUBLE_EQ(whole_sink.writes[i].t_s, bytewise_sink.writes[i].t_s);
  }
}

}  // namespace
}  // namespace lauv::test::nmea_twins
