// The Micro-Modem twin's physics and behaviour: acoustic travel times on the virtual clock,
// the range a reply reports, dropouts/outliers as configured and deterministic per seed,
// heartbeats, boot, the commands DUNE does not use, noise on the line, and the rule that
// every emitted line is a valid sentence.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "micromodem_twin.h"
#include "nmea_twin_harness.h"
#include "random.h"

namespace lauv::test::nmea_twins {
namespace {

shim::MicroModemParams exact_params() {
  shim::MicroModemParams p;
  p.timing_noise_s = 0.0;
  return p;
}

std::vector<std::string> fields_of(const Written& w) {
  return nmea::parse_line(w.text.substr(0, w.text.size() - 2)).fields;
}

double field_value(const Written& w, std::size_t i) { return std::stod(fields_of(w).at(i)); }

TEST(UmodemLbl, ModemPingReplyAtTwoWayTravelTimePlusTurnaround) {
  for (double range_m : {15.0, 300.0, 1234.5, 1900.0}) {
    for (double c : {1500.0, 1480.0}) {
      SCOPED_TRACE(fmt::format("range {} m, c {} m/s", range_m, c));
      SerialWorld world = nmea_world();
      world.environment.sound_speed_m_s = c;
      world.truth.position_ned_m = sim::Vector3(10, 20, 5);
      // A slant range: beacon on the seabed, off in a diagonal direction.
      const sim::Vector3 direction = sim::Vector3(3, -4, 12).normalized();
      world.environment.lbl_beacons = {{4, world.truth.position_ned_m + range_m * direction}};
      RecordingSink sink;
      shim::MicroModemParams params = exact_params();
      params.beacon_modem_address[4] = 6;
      params.modem_turnaround_s = 0.035;
      shim::MicroModemTwin modem(params, 7, &sink);
      modem.set_output(&sink);
      run(modem, world, sink, 0.0, 2.0);
      sink.clear();
      const double t_ping = 2.0;
      send(modem, world, "$CCMPC,1,6\r\n", t_ping);
      const double t_due = t_ping + 2.0 * range_m / c + 0.035;
      // Nothing before the wavefront is back ...
      run(modem, world, sink, 2.0, std::floor(t_due * 100.0) / 100.0);
      EXPECT_TRUE(sink.with_address("CAMPR").empty());
      // ... then the reply, exactly when it arrives.
      run(modem, world, sink, std::floor(t_due * 100.0) / 100.0, 7.0);
      const auto mpr = sink.with_address("CAMPR");
      ASSERT_EQ(mpr.size(), 1u);
      EXPECT_NEAR(mpr[0].t_s, t_due, 1e-9);
      EXPECT_EQ(fields_of(mpr[0]).at(1), "6");
      EXPECT_EQ(fields_of(mpr[0]).at(2), "1");
      // The reported one-way time is the true slant range over the true sound speed.
      EXPECT_NEAR(field_value(mpr[0], 3), range_m / c, 0.5e-4 + 1e-12);
      expect_all_well_formed(sink);
    }
  }
}

TEST(UmodemLbl, NarrowBandTravelTimesAreSlantRangesFromTheTransducer) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(100, -50, 3);
  world.truth.euler.psi_rad = std::numbers::pi / 2;  // heading east
  world.truth.body_to_earth = sim::rotation_from_euler(world.truth.euler);
  world.environment.lbl_beacons = lauv_4fin().environment.lbl_beacons;  // the shipped two, on the seabed
  RecordingSink sink;
  shim::MicroModemParams params = exact_params();
  params.transducer_x_m = 1.0;  // 1 m forward of the CB, i.e. 1 m east here
  shim::MicroModemTwin modem(params, 3, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 5.0);
  sink.clear();
  send(modem, world, "$CCPNT,26000,5,5,2000,25000,27000,0,0,1\r\n", 5.0);
  run(modem, world, sink, 5.0, 7.5);
  const auto tta = sink.with_address("SNTTA");
  ASSERT_EQ(tta.size(), 1u);
  const sim::Vector3 transducer = world.truth.position_ned_m + sim::Vector3(0, 1, 0);
  for (int ch = 0; ch < 2; ++ch) {
    const double slant_m = (world.environment.lbl_beacons[ch].position_ned_m - transducer).norm();
    EXPECT_NEAR(field_value(tta[0], 1 + ch), slant_m / 1500.0, 0.5e-4 + 1e-12);
  }
  EXPECT_NEAR(tta[0].t_s, 5.0 + 2.0 + params.nb_report_delay_s, 1e-9);
  // The replies had really arrived: round trip + turnaround < the report time.
  for (int ch = 0; ch < 2; ++ch) {
    const double slant_m = (world.environment.lbl_beacons[ch].position_ned_m - transducer).norm();
    EXPECT_LT(5.0 + 2 * slant_m / 1500.0 + params.transponder_turnaround_s, tta[0].t_s);
  }
  const nmea::UtcStamp ping_time = nmea::utc_stamp(params.utc_at_t0_s + 5.0, 2);
  EXPECT_EQ(fields_of(tta[0]).at(5), ping_time.hhmmss);
}

TEST(UmodemLbl, MovingVehicleHearsTheReplyWhereItIsWhenItArrives) {
  // Closing on a beacon at 2 m/s: the reply's way back is shorter than the way out.
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 0);
  world.environment.lbl_beacons = {{0, sim::Vector3(1000, 0, 0)}};
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 3, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 1.0);
  const double v = 2.0, c = 1500.0, tat = 0.020;
  send(modem, world, "$CCPNT,26000,5,5,2000,25000,0,0,0,1\r\n", 1.0);
  for (long k = 0; k < 300; ++k) {
    const double t = 1.0 + static_cast<double>(k) * 0.01;
    world.truth.position_ned_m.x() = v * (t - 1.0);
    world.truth.time_s = t;
    shim::DeviceWorld w = world.view();
    advance(modem, sink, t, 0.01, w);
  }
  const auto tta = sink.with_address("SNTTA");
  ASSERT_EQ(tta.size(), 1u);
  const double t_bounce = 1000.0 / c + tat;                    // after the ping
  const double t_arrival = (1000.0 + c * t_bounce) / (c + v);  // c (t - t_bounce) = 1000 - v t
  EXPECT_NEAR(field_value(tta[0], 1), (t_arrival - tat) / 2.0, 1e-4);
  EXPECT_LT(field_value(tta[0], 1), 1000.0 / c - 5e-4);  // clearly shorter than a static ping
}

TEST(UmodemLbl, OutOfReachOrTooLateForTheWindowLeavesTheFieldEmpty) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 0);
  // 1600 m: in acoustic reach (2000 m) but the reply needs 2.15 s > the 2 s listening timeout.
  // 2500 m: beyond reach. 1400 m: fine.
  world.environment.lbl_beacons = {{0, sim::Vector3(1600, 0, 0)}, {1, sim::Vector3(0, 2500, 0)},
                                   {2, sim::Vector3(0, -1400, 0)}};
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 3, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 1.0);
  send(modem, world, "$CCPNT,26000,5,5,2000,25000,27000,28000,0,1\r\n", 1.0);
  run(modem, world, sink, 1.0, 4.0);
  const auto tta = sink.with_address("SNTTA");
  ASSERT_EQ(tta.size(), 1u);
  const auto f = fields_of(tta[0]);
  EXPECT_EQ(f.at(1), "");
  EXPECT_EQ(f.at(2), "");
  EXPECT_EQ(f.at(3), nmea::fixed(1400.0 / 1500.0, 4));
  EXPECT_EQ(f.at(4), "");
}

TEST(UmodemLbl, WrongQueryFrequencyOrUnknownChannelGetsNoReply) {
  SerialWorld world = nmea_world();
  world.environment.lbl_beacons = {{0, sim::Vector3(100, 0, 5)}};
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 3, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 1.0);
  send(modem, world, "$CCPNT,24000,5,5,2000,25000,0,0,0,1\r\n", 1.0);  // transponders listen at 26 kHz
  send(modem, world, "$CCPNT,26000,5,5,2000,0,31000,0,0,1\r\n", 3.5);  // nobody at 31 kHz in this world
  run(modem, world, sink, 1.0, 7.0);
  const auto tta = sink.with_address("SNTTA");
  ASSERT_EQ(tta.size(), 2u);
  EXPECT_EQ(fields_of(tta[0]).at(1), "");
  EXPECT_EQ(fields_of(tta[1]).at(1), "");
  EXPECT_EQ(fields_of(tta[1]).at(2), "");
}

TEST(UmodemLbl, ConfiguredTatIsWhatTheModemSubtracts) {
  SerialWorld world = nmea_world();
  world.environment.lbl_beacons = {{0, sim::Vector3(300, 0, 5)}};
  world.truth.position_ned_m = sim::Vector3(0, 0, 5);
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 3, &sink);  // transponders really wait 20 ms
  run(modem, world, sink, 0.0, 1.0);
  send(modem, world, nmea::sentence("CCCFG,TAT,30"), 1.0);  // the host believes 30 ms
  run(modem, world, sink, 1.0, 2.0);
  ASSERT_EQ(sink.with_address("CACFG").size(), 1u);
  EXPECT_EQ(sink.with_address("CACFG")[0].text, nmea::sentence("CACFG,TAT,30"));
  send(modem, world, "$CCPNT,26000,5,5,2000,25000,0,0,0,1\r\n", 2.0);
  run(modem, world, sink, 2.0, 5.0);
  const auto tta = sink.with_address("SNTTA");
  ASSERT_EQ(tta.size(), 1u);
  EXPECT_EQ(fields_of(tta[0]).at(1), nmea::fixed(300.0 / 1500.0 - 0.005, 4));
}

// Runs n narrow-band pings of two beacons; returns the SNTTA lines.
std::vector<Written> ping_many(const shim::MicroModemParams& params, std::uint64_t seed, int n) {
  SerialWorld world = nmea_world();
  world.truth.position_ned_m = sim::Vector3(0, 0, 5);
  world.environment.lbl_beacons = {{0, sim::Vector3(450, 0, 5)}, {1, sim::Vector3(0, 675, 5)}};
  RecordingSink sink;
  shim::MicroModemTwin modem(params, seed, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 1.0, 0.05);
  for (int i = 0; i < n; ++i) {
    const double t = 1.0 + 3.5 * i;
    send(modem, world, "$CCPNT,26000,5,5,2000,25000,27000,0,0,1\r\n", t);
    run(modem, world, sink, t, t + 3.5, 0.05);
  }
  expect_all_well_formed(sink);
  return sink.with_address("SNTTA");
}

TEST(UmodemLbl, DropoutProbabilityHoldsOverManyPingsAndIsDeterministic) {
  shim::MicroModemParams params = exact_params();
  params.dropout_probability = 0.3;
  const int n = 2000;
  const auto a = ping_many(params, 11, n);
  ASSERT_EQ(a.size(), static_cast<std::size_t>(n));
  int empty = 0;
  for (const auto& w : a) {
    const auto f = fields_of(w);
    for (int ch = 1; ch <= 2; ++ch) {
      if (f.at(ch).empty()) {
        ++empty;
      } else {
        EXPECT_EQ(f.at(ch), ch == 1 ? "0.3000" : "0.4500");  // a reply that comes is right
      }
    }
  }
  const double fraction = empty / (2.0 * n);
  const double sigma = std::sqrt(0.3 * 0.7 / (2.0 * n));
  EXPECT_NEAR(fraction, 0.3, 4 * sigma);
  // Same seed, same run; another seed, another run.
  const auto b = ping_many(params, 11, n);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].text, b[i].text);
  const auto other = ping_many(params, 12, n);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differing += a[i].text != other[i].text;
  EXPECT_GT(differing, 100u);
}

TEST(UmodemLbl, OutliersComeLateByTheMultipathDelay) {
  shim::MicroModemParams params = exact_params();
  params.outlier_probability = 0.2;
  params.outlier_extra_s = 0.05;
  const int n = 1000;
  const auto lines = ping_many(params, 5, n);
  int outliers = 0;
  for (const auto& w : lines) {
    const double tt = field_value(w, 1);
    if (std::abs(tt - 0.3) < 1e-9) continue;
    EXPECT_NEAR(tt, 0.3 + 0.025, 1e-9);  // half the extra round trip
    ++outliers;
  }
  EXPECT_NEAR(outliers / static_cast<double>(n), 0.2, 4 * std::sqrt(0.2 * 0.8 / n));
}

TEST(UmodemLbl, TimingNoiseHasTheConfiguredSpread) {
  shim::MicroModemParams params = exact_params();
  params.timing_noise_s = 2e-4;  // round trip; the one-way value gets half
  const auto lines = ping_many(params, 9, 1000);
  double sum = 0, sum2 = 0;
  for (const auto& w : lines) {
    const double e = field_value(w, 1) - 0.3;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / 1000.0, sd = std::sqrt(sum2 / 1000.0 - mean * mean);
  EXPECT_NEAR(mean, 0.0, 2e-5);
  EXPECT_NEAR(sd, 1e-4, 2e-5);  // with 4-decimal (0.1 ms) rounding
}

TEST(UmodemLbl, HeartbeatEveryPeriodFromBoot) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(shim::MicroModemParams{}, 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 100.0);
  const auto rev = sink.with_address("CAREV");
  ASSERT_EQ(rev.size(), 20u);  // INIT at 0.5 s, then every 5 s
  EXPECT_NE(rev[0].text.find(",INIT,"), std::string::npos);
  for (std::size_t i = 1; i < rev.size(); ++i) {
    EXPECT_NE(rev[i].text.find(",AUV,0.93.0.30*"), std::string::npos);
    EXPECT_NEAR(rev[i].t_s - rev[i - 1].t_s, 5.0, 1e-9);
    // hhmmss from the modem clock (default epoch: midnight)
    EXPECT_EQ(fields_of(rev[i]).at(1), nmea::utc_stamp(1797120000.0 + rev[i].t_s, 0).hhmmss);
  }
  expect_all_well_formed(sink);
}

TEST(UmodemLbl, CommandsWhileBootingAreNotAnsweredAndResetBootsAgain) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(shim::MicroModemParams{}, 1, &sink);
  modem.set_output(&sink);
  send(modem, world, "$CCCFG,SRC,1*31\r\n", 0.2);
  run(modem, world, sink, 0.0, 2.0);
  EXPECT_TRUE(sink.with_address("CACFG").empty());
  EXPECT_TRUE(sink.has_event("ignored_while_booting"));
  send(modem, world, "$CCCFG,SRC,1*31\r\n", 2.0);
  run(modem, world, sink, 2.0, 3.0);
  EXPECT_EQ(sink.with_address("CACFG").size(), 1u);

  sink.clear();
  modem.reset(3.0);
  send(modem, world, "$CCCFG,SRC,1*31\r\n", 3.1);
  run(modem, world, sink, 3.0, 4.0);
  EXPECT_TRUE(sink.with_address("CACFG").empty());
  const auto rev = sink.with_address("CAREV");
  ASSERT_EQ(rev.size(), 1u);
  EXPECT_NE(rev[0].text.find(",INIT,"), std::string::npos);
  EXPECT_NEAR(rev[0].t_s, 3.5, 1e-9);
}

TEST(UmodemLbl, NvramSurvivesAPowerCycle) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(shim::MicroModemParams{}, 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 1.0);
  send(modem, world, "$CCCFG,SRC,5\r\n", 1.0);
  run(modem, world, sink, 1.0, 2.0);
  modem.reset(2.0);
  EXPECT_EQ(modem.address(), 5);
}

TEST(UmodemLbl, ConfigQueryClockAndUnknownCommands) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(shim::MicroModemParams{}, 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 1.0);
  sink.clear();
  send(modem, world, "$CCCFQ,TAT\r\n", 1.0);
  run(modem, world, sink, 1.0, 1.5);
  ASSERT_EQ(sink.writes.size(), 1u);
  EXPECT_EQ(sink.writes[0].text, nmea::sentence("CACFG,TAT,20"));

  sink.clear();
  send(modem, world, "$CCCLK,2027,03,04,05,06,07\r\n", 2.0);
  run(modem, world, sink, 2.0, 2.5);
  ASSERT_EQ(sink.writes.size(), 1u);
  EXPECT_EQ(sink.writes[0].text, nmea::sentence("CACLK,2027,03,04,05,06,07"));
  run(modem, world, sink, 2.5, 6.0);  // the next heartbeat (5.5 s) runs on the new clock
  const auto rev = sink.with_address("CAREV");
  ASSERT_EQ(rev.size(), 1u);
  EXPECT_EQ(fields_of(rev[0]).at(1), "050610");

  sink.clear();
  send(modem, world, "$CCPDT,1,2,3\r\n$CCCFG,SRC\r\n$CCMUC,1,15,XYZ1\r\n", 7.0);
  run(modem, world, sink, 7.0, 7.5);
  ASSERT_EQ(sink.writes.size(), 3u);
  for (const auto& w : sink.writes) EXPECT_EQ(w.text.rfind("$CAERR,", 0), 0u);
  EXPECT_EQ(modem.counters().bad_requests, 3u);
  expect_all_well_formed(sink);
}

TEST(UmodemLbl, ChecksummedAndUncheckedCommandsBothAccepted) {
  SerialWorld world = nmea_world();
  world.environment.lbl_beacons = {{0, sim::Vector3(150, 0, 5)}};
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 1.0);
  const std::string body = "CCPNT,26000,5,5,2000,25000,0,0,0,1";
  send(modem, world, nmea::sentence(body), 1.0);
  send(modem, world, "$" + body + "\r\n", 4.5);
  send(modem, world, "$CCCFG,CTO,10*1b\r\n", 8.0);  // lower-case checksum digits
  run(modem, world, sink, 1.0, 9.0);
  EXPECT_EQ(sink.with_address("SNPNT").size(), 2u);
  EXPECT_EQ(sink.with_address("SNTTA").size(), 2u);
  EXPECT_EQ(sink.with_address("CACFG").size(), 1u);
  EXPECT_EQ(modem.counters().bad_requests, 0u);
}

TEST(UmodemLbl, LineNoiseNeverBreaksTheTwinOrItsOutput) {
  SerialWorld world = nmea_world();
  world.environment.lbl_beacons = {{0, sim::Vector3(450, 0, 5)}, {1, sim::Vector3(0, 675, 5)}};
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 1, &sink);
  modem.set_output(&sink);
  sim::Random noise(42);
  run(modem, world, sink, 0.0, 1.0);
  std::size_t cfg_sent = 0;
  for (int i = 0; i < 300; ++i) {
    const double t = 1.0 + 0.5 * i;
    std::string junk;
    const int len = static_cast<int>(noise.uniform() * 40);
    for (int k = 0; k < len; ++k) junk.push_back(static_cast<char>(noise.next_u64() & 0xFF));
    // Noise, then a good command on its own line: the twin resynchronises on '$'.
    send(modem, world, junk, t);
    send(modem, world, "\r\n$CCCFG,SRC,1*31\r\n", t);
    ++cfg_sent;
    run(modem, world, sink, t, t + 0.5);
  }
  EXPECT_GE(sink.with_address("CACFG").size(), cfg_sent);
  EXPECT_GT(modem.counters().discarded_bytes, 1000u);
  expect_all_well_formed(sink);
}

TEST(UmodemLbl, MiniPacketAfterAPingWaitsForTheAcousticChannel) {
  SerialWorld world = nmea_world();
  world.environment.lbl_beacons = {{0, sim::Vector3(450, 0, 5)}};
  RecordingSink sink;
  shim::MicroModemTwin modem(exact_params(), 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 1.0);
  send(modem, world, "$CCPNT,26000,5,5,2000,25000,0,0,0,1\r\n", 1.0);
  send(modem, world, "$CCMUC,1,15,11C2*33\r\n", 1.5);  // while the modem still listens
  run(modem, world, sink, 1.0, 6.0);
  const auto tta = sink.with_address("SNTTA");
  const auto txp = sink.with_address("CATXP");
  ASSERT_EQ(tta.size(), 1u);
  ASSERT_EQ(txp.size(), 1u);
  EXPECT_NEAR(sink.with_address("CAMUC").at(0).t_s, 1.52, 1e-9);  // the echo is immediate
  EXPECT_GT(txp[0].t_s, tta[0].t_s);                               // the transmission is not
}

}  // namespace
}  // namespace lauv::test::nmea_twins

namespace lauv::test::nmea_twins {
namespace {

// Collects a params struct's declarations the way the bridge's config loader sees them.
struct DeclaredParams {
  std::vector<std::string> keys;
  bool defaults_in_range = true;
  void number(const char* key, double& value, double min, double max, const char*, const char*) {
    keys.emplace_back(key);
    defaults_in_range = defaults_in_range && value >= min && value <= max;
  }
  void flag(const char* key, bool&, const char*) { keys.emplace_back(key); }
};

TEST(UmodemLbl, ParamsDeclaredOnceWithDefaultsInRange) {
  shim::MicroModemParams params;
  DeclaredParams declared;
  params.visit(declared);
  EXPECT_TRUE(declared.defaults_in_range);
  std::vector<std::string> sorted = declared.keys;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
  EXPECT_NE(std::find(sorted.begin(), sorted.end(), "reply_latency_s"), sorted.end());
  EXPECT_NE(std::find(sorted.begin(), sorted.end(), "dropout_probability"), sorted.end());
  EXPECT_NE(std::find(sorted.begin(), sorted.end(), "beacon7_modem_address"), sorted.end());
}

TEST(UmodemLbl, RevZeroStopsTheHeartbeat) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  shim::MicroModemTwin modem(shim::MicroModemParams{}, 1, &sink);
  modem.set_output(&sink);
  run(modem, world, sink, 0.0, 1.0);
  send(modem, world, "$CCCFG,REV,0\r\n", 1.0);
  sink.clear();
  run(modem, world, sink, 1.0, 30.0);
  EXPECT_TRUE(sink.with_address("CAREV").empty());
  EXPECT_EQ(sink.with_address("CACFG").size(), 1u);
}

}  // namespace
}  // namespace lauv::test::nmea_twins
