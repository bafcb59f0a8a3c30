// Micro-Modem pings between vehicles (a world of several LAUVs): two twins on two moving
// vehicles, the bridge's part (positions, DeviceWorld::acoustic_peers, routing the delivered
// pings to the other twin's hear_ping) done by hand. The $CAMPR one-way time is checked against
// the two-way geometry of vehicles at constant velocity, solved here in closed form.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "acoustic_propagation.h"
#include "micromodem_twin.h"
#include "nmea_twin_harness.h"

namespace lauv::test::nmea_twins {
namespace {

std::vector<std::string> fields_of(const Written& w) {
  return nmea::parse_line(w.text.substr(0, w.text.size() - 2)).fields;
}

double field_value(const Written& w, std::size_t i) { return std::stod(fields_of(w).at(i)); }

struct Track {
  sim::Vector3 p0_ned_m;
  sim::Vector3 v_ned_m_s = sim::Vector3::Zero();
  sim::Vector3 at(double t_s) const { return p0_ned_m + v_ned_m_s * t_s; }
};

// The time after t_emit at which a front from `source` meets `receiver`: |r(t) - s| = c (t - t_emit),
// the positive root of (|v|^2 - c^2) tau^2 + 2 q.v tau + |q|^2 = 0 with q = r(t_emit) - s.
double front_meets_s(const sim::Vector3& source, double t_emit_s, const Track& receiver, double c) {
  const sim::Vector3 q = receiver.at(t_emit_s) - source;
  const sim::Vector3& v = receiver.v_ned_m_s;
  const double a = c * c - v.squaredNorm();
  const double qv = q.dot(v);
  return t_emit_s + (qv + std::sqrt(qv * qv + a * q.squaredNorm())) / a;
}

struct TwoWay {
  double t_hit_s;   // the query reaches the peer
  double t_back_s;  // the reply reaches us
  double one_way_s;
};

TwoWay analytic_two_way(const Track& self, const Track& peer, double t_query_s, double turnaround_s, double c) {
  TwoWay r{};
  r.t_hit_s = front_meets_s(self.at(t_query_s), t_query_s, peer, c);
  const double t_bounce = r.t_hit_s + turnaround_s;
  r.t_back_s = front_meets_s(peer.at(r.t_hit_s), t_bounce, self, c);
  r.one_way_s = (r.t_back_s - t_query_s - turnaround_s) / 2.0;
  return r;
}

shim::MicroModemParams modem_params(double address) {
  shim::MicroModemParams p;
  p.timing_noise_s = 0.0;
  p.address = address;
  return p;
}

// Vehicle A (modem 1) and vehicle B (modem 2) in one world; A's deliveries go to B as the bridge would.
class TwoVehicles {
 public:
  TwoVehicles(const shim::MicroModemParams& a_params, const shim::MicroModemParams& b_params, std::uint64_t seed)
      : a(a_params, seed, &a_sink), b(b_params, seed + 1, &b_sink) {}

  void place(double t_s) {
    a_world.truth.time_s = b_world.truth.time_s = t_s;
    a_world.truth.position_ned_m = a_track.at(t_s);
    b_world.truth.position_ned_m = b_track.at(t_s);
    a_world.acoustic_peers = {{"lauv-b", b_address, b_track.at(t_s)}};
    b_world.acoustic_peers = {{"lauv-a", 1, a_track.at(t_s)}};
  }

  void run(double t_from, double t_to, double dt = 0.01) {
    const long steps = std::lround((t_to - t_from) / dt);
    for (long k = 0; k < steps; ++k) {
      const double t = t_from + static_cast<double>(k) * dt;
      place(t);
      shim::DeviceWorld wa = a_world.view();
      advance(a, a_sink, t, dt, wa);
      for (const auto& d : a.take_pings_delivered()) {
        delivered.push_back(d);
        b.hear_ping(d.source_address, d.destination_address, d.t_arrival_s);
      }
      shim::DeviceWorld wb = b_world.view();
      advance(b, b_sink, t, dt, wb);
    }
  }

  void ping_from_a(const std::string& line, double t_s) {
    place(t_s);
    send(a, a_world, line, t_s);
  }

  Track a_track{sim::Vector3(0, 0, 5)};
  Track b_track{sim::Vector3(600, 0, 5)};
  int b_address = 2;
  SerialWorld a_world = nmea_world(), b_world = nmea_world();
  RecordingSink a_sink, b_sink;
  shim::MicroModemTwin a, b;
  std::vector<shim::PingDelivery> delivered;
};

TEST(UmodemPeerPing, WavefrontMeetsAMovingReceiverOnItsSegment) {
  const sim::Vector3 source(0, 0, 0);
  // Static receiver 1500 m away: one second.
  const sim::LinearTrack still{0.0, 2.0, sim::Vector3(1500, 0, 0), sim::Vector3(1500, 0, 0)};
  ASSERT_TRUE(sim::wavefront_arrival_s(source, 0.0, 1500.0, still, 0.0, 2.0).has_value());
  EXPECT_NEAR(*sim::wavefront_arrival_s(source, 0.0, 1500.0, still, 0.0, 2.0), 1.0, 1e-11);
  // Not there yet at the end of the interval, or an empty interval: nothing.
  EXPECT_FALSE(sim::wavefront_arrival_s(source, 0.0, 1500.0, still, 0.0, 0.99).has_value());
  EXPECT_FALSE(sim::wavefront_arrival_s(source, 0.0, 1500.0, still, 1.5, 1.2).has_value());
  // Already past at the start of the interval: its start.
  EXPECT_DOUBLE_EQ(*sim::wavefront_arrival_s(source, 0.0, 1500.0, still, 1.2, 1.5), 1.2);
  // Closing at 30 m/s from 1530 m at t = 0: 1530 - 30 t = 1500 t.
  const sim::LinearTrack closing{0.0, 2.0, sim::Vector3(1530, 0, 0), sim::Vector3(1470, 0, 0)};
  EXPECT_NEAR(*sim::wavefront_arrival_s(source, 0.0, 1500.0, closing, 0.0, 2.0), 1.0, 1e-11);
  // Linear in between the samples, opening at 50 m/s: 1500 (t - 9.5) = 1000 + 50 (t - 10).
  const sim::LinearTrack opening{10.0, 12.0, sim::Vector3(0, 1000, 0), sim::Vector3(0, 1100, 0)};
  EXPECT_NEAR(*sim::wavefront_arrival_s(source, 9.5, 1500.0, opening, 10.0, 12.0), 14750.0 / 1450.0, 1e-11);
}

TEST(UmodemPeerPing, OneWayTimeIsTheTwoWayGeometryOfMovingVehicles) {
  struct Case {
    const char* name;
    Track a, b;
    double c;
  };
  const Case cases[] = {
      {"opening fast", {sim::Vector3(0, 0, 5), sim::Vector3(-3, 0, 0)}, {sim::Vector3(1000, 0, 5), sim::Vector3(3, 0, 0)}, 1500.0},
      {"closing, crossing, deeper", {sim::Vector3(0, 0, 5), sim::Vector3(2, 0.5, 0.1)},
       {sim::Vector3(800, 300, 20), sim::Vector3(-1.5, -2.0, 0)}, 1500.0},
      {"other sound speed", {sim::Vector3(-50, 20, 2), sim::Vector3(1.2, -1.2, 0)},
       {sim::Vector3(-200, -1200, 40), sim::Vector3(0, 2.5, 0)}, 1480.0},
  };
  for (const auto& k : cases) {
    SCOPED_TRACE(k.name);
    TwoVehicles w(modem_params(1), modem_params(2), 5);
    w.a_track = k.a;
    w.b_track = k.b;
    w.a_world.environment.sound_speed_m_s = w.b_world.environment.sound_speed_m_s = k.c;
    // The command comes in the middle of a step, as the bridge delivers bytes.
    const double t_query = 2.004, tat = 0.020, dt = 0.01;
    w.run(0.0, 2.01);
    w.ping_from_a("$CCMPC,1,2\r\n", t_query);
    w.run(2.01, 6.0);
    const TwoWay expected = analytic_two_way(k.a, k.b, t_query, tat, k.c);

    ASSERT_EQ(w.a_sink.with_address("CAMPC").size(), 1u);
    const auto mpr = w.a_sink.with_address("CAMPR");
    ASSERT_EQ(mpr.size(), 1u);
    EXPECT_EQ(fields_of(mpr[0]).at(1), "2");
    EXPECT_EQ(fields_of(mpr[0]).at(2), "1");
    EXPECT_NEAR(field_value(mpr[0], 3), expected.one_way_s, 0.5e-4 + 1e-9);  // 4 decimals
    // Heard once the reply is there, within the step that follows it.
    EXPECT_GE(mpr[0].t_s, expected.t_back_s - 1e-9);
    EXPECT_LE(mpr[0].t_s, expected.t_back_s + dt + 1e-9);

    // The query reached B when the geometry says; B's modem says so on its serial line.
    ASSERT_EQ(w.delivered.size(), 1u);
    EXPECT_EQ(w.delivered[0].vehicle, "lauv-b");
    EXPECT_EQ(w.delivered[0].destination_address, 2);
    EXPECT_EQ(w.delivered[0].source_address, 1);
    EXPECT_NEAR(w.delivered[0].t_arrival_s, expected.t_hit_s, 1e-9);
    const auto mpa = w.b_sink.with_address("CAMPA");
    ASSERT_EQ(mpa.size(), 1u);
    EXPECT_EQ(mpa[0].text, nmea::sentence("CAMPA,1,2"));
    EXPECT_GE(mpa[0].t_s, expected.t_hit_s - 1e-9);
    EXPECT_LE(mpa[0].t_s, expected.t_hit_s + dt + 1e-9);
    EXPECT_TRUE(w.b_sink.with_address("CAMPR").empty());
    EXPECT_FALSE(w.a_sink.has_event("lbl_no_reply"));
    expect_all_well_formed(w.a_sink);
    expect_all_well_formed(w.b_sink);
  }
}

TEST(UmodemPeerPing, MotionChangesTheTimeBeyondTheReportedResolution) {
  // Opening at 6 m/s: the moving answer is clearly not the range at the query.
  TwoVehicles w(modem_params(1), modem_params(2), 5);
  w.a_track = {sim::Vector3(0, 0, 5), sim::Vector3(-3, 0, 0)};
  w.b_track = {sim::Vector3(1000, 0, 5), sim::Vector3(3, 0, 0)};
  w.run(0.0, 2.0);
  w.ping_from_a("$CCMPC,1,2\r\n", 2.0);
  w.run(2.0, 6.0);
  const auto mpr = w.a_sink.with_address("CAMPR");
  ASSERT_EQ(mpr.size(), 1u);
  const double static_one_way = (w.b_track.at(2.0) - w.a_track.at(2.0)).norm() / 1500.0;
  EXPECT_GT(field_value(mpr[0], 3) - static_one_way, 2e-3);
}

TEST(UmodemPeerPing, DetectionNoiseAveragesOutOverManyPings) {
  shim::MicroModemParams a_params = modem_params(1);
  a_params.timing_noise_s = 2e-4;  // round trip: the one-way time gets half
  TwoVehicles w(a_params, modem_params(2), 17);
  w.a_track = {sim::Vector3(0, 0, 5), sim::Vector3(1.0, 0, 0)};
  w.b_track = {sim::Vector3(600, -100, 10), sim::Vector3(1.0, 0.3, 0)};
  const int n = 300;
  const double period = 5.0, dt = 0.02;
  w.run(0.0, 1.0, dt);
  std::vector<double> expected;
  for (int i = 0; i < n; ++i) {
    const double t = 1.0 + period * i;
    w.ping_from_a("$CCMPC,1,2\r\n", t);
    w.run(t, t + period, dt);
    expected.push_back(analytic_two_way(w.a_track, w.b_track, t, 0.020, 1500.0).one_way_s);
  }
  const auto mpr = w.a_sink.with_address("CAMPR");
  ASSERT_EQ(mpr.size(), static_cast<std::size_t>(n));
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double e = field_value(mpr[i], 3) - expected[i];
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // Jitter 1e-4 s one-way, plus the 4-decimal rounding (uniform over 1e-4 s).
  const double sigma = std::sqrt(1e-4 * 1e-4 + 1e-8 / 12.0);
  EXPECT_LT(std::abs(mean), 3.0 * sigma / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(sd, sigma, 0.2 * sigma);
  EXPECT_EQ(w.delivered.size(), static_cast<std::size_t>(n));
}

TEST(UmodemPeerPing, PeerBeyondMaxRangeGivesAnEventAndNoReply) {
  for (double range_m : {1900.0, 2500.0}) {
    SCOPED_TRACE(range_m);
    TwoVehicles w(modem_params(1), modem_params(2), 5);  // max_range_m 2000
    w.b_track = {sim::Vector3(0, range_m, 5)};
    w.run(0.0, 2.0);
    w.ping_from_a("$CCMPC,1,2\r\n", 2.0);
    w.run(2.0, 8.0);
    const bool in_reach = range_m < 2000.0;
    EXPECT_EQ(w.a_sink.with_address("CAMPR").size(), in_reach ? 1u : 0u);
    EXPECT_EQ(w.delivered.size(), in_reach ? 1u : 0u);
    EXPECT_EQ(w.b_sink.with_address("CAMPA").size(), in_reach ? 1u : 0u);
    EXPECT_EQ(w.a_sink.has_event("lbl_out_of_reach"), !in_reach);
    EXPECT_EQ(w.a_sink.has_event("lbl_no_reply"), !in_reach);
    if (in_reach) {
      EXPECT_NEAR(field_value(w.a_sink.with_address("CAMPR")[0], 3), range_m / 1500.0, 0.5e-4 + 1e-9);
    }
  }
}

TEST(UmodemPeerPing, AddressZeroOrUnknownIsNoSuchModem) {
  TwoVehicles w(modem_params(1), modem_params(2), 5);
  w.run(0.0, 1.0);
  w.ping_from_a("$CCMPC,1,9\r\n", 1.0);
  w.run(1.0, 5.0);
  w.b_address = 0;  // a vehicle whose modem has no address never answers, not even to 0
  w.ping_from_a("$CCMPC,1,0\r\n", 5.0);
  w.run(5.0, 10.0);
  EXPECT_EQ(w.a_sink.with_address("CAMPC").size(), 2u);
  EXPECT_TRUE(w.a_sink.with_address("CAMPR").empty());
  EXPECT_EQ(w.a_sink.count_events("lbl_no_such_modem"), 2u);
  EXPECT_TRUE(w.delivered.empty());
  EXPECT_TRUE(w.b_sink.with_address("CAMPA").empty());
}

TEST(UmodemPeerPing, AVehicleWinsOverAWorldBeaconOfTheSameAddress) {
  shim::MicroModemParams a_params = modem_params(1);
  a_params.beacon_modem_address[4] = 2;
  TwoVehicles w(a_params, modem_params(2), 5);
  w.a_world.environment.lbl_beacons = {{4, sim::Vector3(300, 0, 5)}};
  w.b_track = {sim::Vector3(0, 900, 5)};
  w.run(0.0, 1.0);
  w.ping_from_a("$CCMPC,1,2\r\n", 1.0);
  w.run(1.0, 5.0);
  const auto mpr = w.a_sink.with_address("CAMPR");
  ASSERT_EQ(mpr.size(), 1u);
  EXPECT_EQ(fields_of(mpr[0]).at(3), "0.6000");  // the vehicle's 900 m, not the beacon's 300 m
  EXPECT_EQ(w.a_sink.count_events("lbl_address_conflict"), 1u);
  EXPECT_EQ(w.delivered.size(), 1u);
}

// 100 beacon pings (address 6) and 100 vehicle pings (address 2), alternating, with dropouts and outliers.
struct AlternatingPings {
  std::vector<std::string> beacon_lines, vehicle_lines;  // A's $CAMPR
  std::size_t delivered = 0;
};

AlternatingPings alternate_pings(double peer_range_m) {
  shim::MicroModemParams a_params = modem_params(1);
  a_params.beacon_modem_address[4] = 6;
  a_params.dropout_probability = 0.3;
  a_params.outlier_probability = 0.2;
  a_params.timing_noise_s = 1e-4;
  TwoVehicles w(a_params, modem_params(2), 23);
  w.a_world.environment.lbl_beacons = {{4, sim::Vector3(450, 0, 5)}};
  w.b_track = {sim::Vector3(0, peer_range_m, 5)};
  w.run(0.0, 1.0, 0.05);
  for (int i = 0; i < 200; ++i) {
    const double t = 1.0 + 5.0 * i;
    w.ping_from_a(i % 2 == 0 ? "$CCMPC,1,6\r\n" : "$CCMPC,1,2\r\n", t);
    w.run(t, t + 5.0, 0.05);
  }
  AlternatingPings out;
  for (const auto& line : w.a_sink.with_address("CAMPR"))
    (fields_of(line).at(1) == "6" ? out.beacon_lines : out.vehicle_lines).push_back(line.text);
  out.delivered = w.delivered.size();
  return out;
}

TEST(UmodemPeerPing, AVehiclePingDrawsAsABeaconPingSoStreamsDoNotShift) {
  const AlternatingPings in_reach = alternate_pings(700.0);
  const AlternatingPings out_of_reach = alternate_pings(2500.0);
  // About 30 % of the replies lost, for the beacon and the vehicle alike ...
  EXPECT_GT(in_reach.beacon_lines.size(), 55u);
  EXPECT_LT(in_reach.beacon_lines.size(), 85u);
  EXPECT_GT(in_reach.vehicle_lines.size(), 55u);
  EXPECT_LT(in_reach.vehicle_lines.size(), 85u);
  // ... but a lost reply is lost on its way back: the vehicle heard every query.
  EXPECT_EQ(in_reach.delivered, 100u);
  // Whatever the vehicle pings' outcome, the beacon pings come out the same.
  EXPECT_EQ(in_reach.beacon_lines, out_of_reach.beacon_lines);
  EXPECT_TRUE(out_of_reach.vehicle_lines.empty());
  EXPECT_EQ(out_of_reach.delivered, 0u);
}

struct DecodedLines : shim::DecodedSink {
  void decoded(double, bool from_driver, std::string_view text) override {
    if (!from_driver) replies.emplace_back(text);
  }
  std::vector<std::string> replies;
};

TEST(UmodemPeerPing, PingedModemSaysCampaOnlyBootedAndAddressed) {
  SerialWorld world = nmea_world();
  RecordingSink sink;
  DecodedLines decoded;
  shim::MicroModemTwin modem(modem_params(2), 1, &sink);
  modem.set_output(&sink);
  modem.set_decoded_sink(&decoded);
  sink.decoded_sink = &decoded;  // the replies' lines, as they go out
  modem.hear_ping(1, 2, 0.2);  // still booting (0.5 s)
  modem.hear_ping(1, 3, 1.2);  // for another modem
  modem.hear_ping(1, 2, 3.456);
  modem.hear_ping(200, 2, 3.5);  // not an address
  run(modem, world, sink, 0.0, 5.0);
  const auto mpa = sink.with_address("CAMPA");
  ASSERT_EQ(mpa.size(), 1u);
  EXPECT_EQ(mpa[0].text, nmea::sentence("CAMPA,1,2"));
  EXPECT_NEAR(mpa[0].t_s, 3.456, 1e-12);
  EXPECT_EQ(sink.count_events("ping_not_heard"), 2u);
  EXPECT_NE(std::find(decoded.replies.begin(), decoded.replies.end(), "$CAMPA,1,2 ping from modem 1 heard"),
            decoded.replies.end());
  expect_all_well_formed(sink);
}

}  // namespace
}  // namespace lauv::test::nmea_twins
