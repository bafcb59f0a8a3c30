// What the live view is fed of a vehicle: samples at 0.1 s of virtual time, bounded to 60 s;
// the twins' reported values decoded from the bridge's own CAN frames; per-ID periods; events.
#include <gtest/gtest.h>

#include <cmath>

#include "test_paths.h"
#include "web/vehicle_feed.h"

namespace lauv::bridge {
namespace {

can::Database shipped_dbc() { return can::Database::load_file(test::source_path("can-defs/lauv.dbc")); }

// Steps [t_from_s, t_to_s] of 10 ms at 2 m.
void steps(VehicleFeed& feed, double t_from_s, double t_to_s) {
  sim::VehicleState s;
  s.position_ned_m = sim::Vector3(10.0, -3.0, 2.0);
  sim::ActuatorState a;
  a.fin_angles_rad = {0.1, -0.1, 0.0, 0.0};
  a.propeller_rpm = 1000.0;
  sim::ActuatorSetpoints set;
  set.fin_angles_rad = {0.2, -0.2, 0.0, 0.0};
  set.propeller_rpm = 1200.0;
  for (double t = t_from_s; t <= t_to_s + 1e-9; t += 0.01) {
    s.time_s = t;
    feed.after_step(t, s, a, set);
  }
}

TEST(VehicleFeed, SamplesEveryTenthOfASecondAndKeepsSixtySeconds) {
  VehicleFeed feed(nullptr);
  sim::VehicleState s;
  sim::ActuatorState a;
  a.fin_angles_rad = {0.1, -0.1, 0.0, 0.0};
  a.propeller_rpm = 1000.0;
  sim::ActuatorSetpoints set;
  set.fin_angles_rad = {0.2, -0.2};
  set.propeller_rpm = 1200.0;
  for (int k = 0; k <= 100; ++k) {  // 0 .. 1 s in 10-ms steps
    s.time_s = k * 0.01;
    s.position_ned_m.z() = k * 0.01;
    feed.after_step(k * 0.01, s, a, set);
  }
  nlohmann::ordered_json first = feed.take_new_samples();
  ASSERT_EQ(first.size(), 11u);  // 0.0, 0.1, ..., 1.0
  EXPECT_DOUBLE_EQ(first[3]["t"].get<double>(), 0.3);
  EXPECT_NEAR(first[3]["depth_m"].get<double>(), 0.3, 1e-9);
  EXPECT_DOUBLE_EQ(first[0]["rpm"].get<double>(), 1000.0);
  EXPECT_DOUBLE_EQ(first[0]["rpm_set"].get<double>(), 1200.0);
  ASSERT_EQ(first[0]["fins_deg"].size(), 4u);
  EXPECT_NEAR(first[0]["fins_deg"][0].get<double>(), 0.1 * 180.0 / M_PI, 0.01);
  EXPECT_NEAR(first[0]["fins_set_deg"][1].get<double>(), -0.2 * 180.0 / M_PI, 0.01);
  EXPECT_DOUBLE_EQ(first[0]["fins_set_deg"][3].get<double>(), 0.0);  // a fin the twins never commanded
  EXPECT_TRUE(feed.take_new_samples().empty());                      // nothing new yet

  for (int k = 101; k <= 10000; ++k) {  // to 100 s
    s.time_s = k * 0.01;
    feed.after_step(k * 0.01, s, a, set);
  }
  EXPECT_EQ(feed.sample_count(), 601u);  // 60 s back from the newest, and the newest
  const nlohmann::ordered_json all = feed.all_samples();
  EXPECT_NEAR(all.front()["t"].get<double>(), 40.0, 1e-9);
  EXPECT_NEAR(all.back()["t"].get<double>(), 100.0, 1e-9);
  // A page that missed 99 s gets what is still held, not more.
  EXPECT_EQ(feed.take_new_samples().size(), 601u);
}

TEST(VehicleFeed, ShowsWhatTheTwinsPutOnTheWire) {
  VehicleFeed feed(nullptr);
  steps(feed, 0.0, 0.0);
  EXPECT_TRUE(feed.take_new_samples()[0]["reported"].empty());  // nothing reported yet
  feed.measured(0.05, "keller", "depth_m", 2.5);
  feed.measured(0.05, "ahrs", "roll_deg", 3.0);
  feed.measured(0.05, "ahrs", "pitch_deg", -6.0);
  feed.measured(0.05, "ahrs", "heading_deg", -90.0);
  feed.measured(0.05, "ahrs", "no_such_quantity", 1.0);
  steps(feed, 0.01, 0.1);
  const nlohmann::ordered_json samples = feed.take_new_samples();
  ASSERT_FALSE(samples.empty());
  const auto& reported = samples.back()["reported"];
  EXPECT_EQ(reported.size(), 4u);
  EXPECT_DOUBLE_EQ(reported["depth_m"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(reported["roll_deg"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(reported["pitch_deg"].get<double>(), -6.0);
  EXPECT_NEAR(reported["heading_deg"].get<double>(), 270.0, 1e-9);  // a compass's 0..360
}

TEST(VehicleFeed, HistogramsEachIdsPeriodAroundItsMedian) {
  const can::Database dbc = shipped_dbc();
  VehicleFeed feed(&dbc);
  const can::MessageDef& euler = dbc.message("AHRS_Euler");
  can::CanFrame e{euler.id, euler.length};
  double t = 1000.0;
  for (int i = 0; i < 300; ++i) {  // 20 ms; every 4th 1.2 ms late; one 10-s gap (a pause)
    t += i == 150 ? 10.0 : 0.020 + ((i % 4 == 0) ? 0.0012 : 0.0);
    feed.can_frame(t, e, false, 0.0);
  }
  feed.can_frame(t, e, true, 0.0);  // received from the bus: not the bridge's period
  const nlohmann::ordered_json ids = feed.id_periods_json();
  ASSERT_EQ(ids.size(), 1u);
  const auto& id = ids[0];
  EXPECT_EQ(id["name"], "AHRS_Euler");
  EXPECT_EQ(id["frames"], 300);
  EXPECT_NEAR(id["period_median_s"].get<double>(), 0.020, 1e-9);
  EXPECT_GT(id["period_mean_s"].get<double>(), 0.05);  // the gap moves the mean...
  const auto& hist = id["hist"];
  ASSERT_EQ(hist.size(), 20u);
  std::uint64_t total = 0;
  for (const auto& n : hist) total += n.get<std::uint64_t>();
  EXPECT_EQ(total, 256u);  // the last 256 periods
  // ...not the histogram: on time in [0, 0.5) ms, 1.2 ms late in [1.0, 1.5) ms, the gap in the last bin.
  EXPECT_EQ(hist[10].get<int>(), 191);
  EXPECT_EQ(hist[12].get<int>(), 64);
  EXPECT_EQ(hist[19].get<int>(), 1);
}

TEST(VehicleFeed, AQuietTwinsLastReadingIsNotShown) {
  VehicleFeed feed(nullptr);
  feed.measured(0.0, "keller", "depth_m", 1.0);
  steps(feed, 0.0, 1.0);
  EXPECT_TRUE(feed.take_new_samples().back()["reported"].contains("depth_m"));
  steps(feed, 1.01, 3.0);  // no reading for 3 s
  EXPECT_FALSE(feed.take_new_samples().back()["reported"].contains("depth_m"));
}

TEST(VehicleFeed, WithoutAPageNothingPilesUp) {
  VehicleFeed feed(nullptr);
  steps(feed, 0.0, 1.0);
  for (int i = 0; i < 300; ++i) feed.event(0.5, "gps", "fix", "");
  feed.skip_to_now();
  EXPECT_TRUE(feed.take_new_samples().empty());
  EXPECT_TRUE(feed.take_new_events().empty());
  EXPECT_EQ(feed.all_samples().size(), 11u);  // the history stays, for a page's hello
}

TEST(VehicleFeed, PassesEventsOnceAndBoundsABurst) {
  VehicleFeed feed(nullptr);
  feed.event(1.0, "ahrs", "boot", "ready");
  feed.event(1.5, "keller", "bad_request", "crc \x01");
  nlohmann::ordered_json events = feed.take_new_events();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0]["device"], "ahrs");
  EXPECT_EQ(events[1]["kind"], "bad_request");
  EXPECT_EQ(events[1]["detail"].get<std::string>().find('\x01'), std::string::npos);  // escaped, as in the log
  EXPECT_TRUE(feed.take_new_events().empty());
  for (int i = 0; i < 250; ++i) feed.event(2.0, "gps", "fix", "");
  EXPECT_EQ(feed.take_new_events().size(), VehicleFeed::kMaxEventsPerUpdate);
  EXPECT_EQ(feed.events_skipped(), 50u);
  EXPECT_EQ(feed.recent_events().size(), 50u);  // what a page that connects now sees
}

}  // namespace
}  // namespace lauv::bridge
