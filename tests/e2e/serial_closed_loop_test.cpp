// The serial closed loop, end to end and in real time: `lauv-hil run` with the serial twins
// on ptys, and `lauv-onboard-serial` (a separate process that knows only the devices' wire
// protocols) diving the vehicle to 3 m and holding heading through the BROOM, SCRTv4, Keller
// and 3DM-GX3 lines, pinging the LBL transponders through the Micro-Modem. Judged on the
// bridge's truth.csv: what the vehicle really did, and whether every LBL range the on-board
// side received matches the true geometry within the configured acoustic noise.
//
// LAUV_SERIAL_CLOSED_LOOP_EXTRA_ARGS (space separated) is appended to the controller's
// command line: e.g. "--servo-directions 1,1,1,1" (fins mapped wrong) makes this test fail.
#include <signal.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bridge_run.h"
#include "config/bridge_config.h"
#include "child_process.h"
#include "micromodem_twin.h"
#include "run_command.h"
#include "run_logs.h"
#include "test_paths.h"
#include "truth_log.h"

namespace lauv::test {
namespace {

constexpr double kDepthRef_m = 3.0;
constexpr double kHeadingRef_deg = 60.0;
constexpr double kSpeed_m_s = 1.2;
constexpr double kMissionDuration_s = 70.0;  // virtual = real time
constexpr double kSteadyWindow_s = 20.0;
constexpr double kDepthTolerance_m = 0.3;
constexpr double kHeadingTolerance_deg = 5.0;
constexpr double kRangeSigmas = 4.0;
// The twin starts a ping at the physics step after the line arrives (10 ms) plus pty and
// scheduling delay: how far the truth row can be from the true query time.
constexpr double kPingTimeSlop_s = 0.03;
// $SNTTA carries 4 decimals of seconds (micromodem-lbl.md): half a step of range quantisation.
constexpr double kTravelTimeQuantum_s = 1e-4;

double wrap_deg(double deg) {
  double d = std::fmod(deg + 180.0, 360.0);
  if (d < 0.0) d += 360.0;
  return d - 180.0;
}

std::vector<std::string> split_words(const char* text) {
  std::vector<std::string> words;
  if (!text) return words;
  std::istringstream in(text);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

// Position of a point fixed on the body (offset from the CB, body axes) in NED.
std::array<double, 3> body_point_ned(const TruthRow& r, const sim::Vector3& offset_m) {
  const double deg = std::numbers::pi / 180.0;
  const double phi = r.roll_deg * deg, theta = r.pitch_deg * deg, psi = r.heading_deg * deg;
  const double cf = std::cos(phi), sf = std::sin(phi), ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(psi), sp = std::sin(psi);
  const double x = offset_m.x(), y = offset_m.y(), z = offset_m.z();
  return {r.x_m + cp * ct * x + (cp * st * sf - sp * cf) * y + (cp * st * cf + sp * sf) * z,
          r.y_m + sp * ct * x + (sp * st * sf + cp * cf) * y + (sp * st * cf - cp * sf) * z,
          r.depth_m - st * x + ct * sf * y + ct * cf * z};
}

double distance_m(const std::array<double, 3>& a, const sim::Vector3& b) {
  return std::sqrt((a[0] - b.x()) * (a[0] - b.x()) + (a[1] - b.y()) * (a[1] - b.y()) + (a[2] - b.z()) * (a[2] - b.z()));
}

struct Stats {
  std::size_t n = 0;
  double sum = 0, sum_sq = 0, max_abs = 0;
  void add(double v) {
    ++n;
    sum += v;
    sum_sq += v * v;
    max_abs = std::max(max_abs, std::abs(v));
  }
  double mean() const { return n ? sum / double(n) : 0.0; }
  double rms() const { return n ? std::sqrt(sum_sq / double(n)) : 0.0; }
  double std_dev() const { return n > 1 ? std::sqrt(std::max(0.0, sum_sq / double(n) - mean() * mean())) : 0.0; }
};

// What the vehicle really did (truth.csv): the steady state in the last kSteadyWindow_s of the
// mission, and every fin moved.
void expect_the_dive_and_the_heading_held(const TruthLog& truth, double mission_start_wall_s, double mission_end_wall_s) {
  const auto window = truth.between_wall(mission_end_wall_s - kSteadyWindow_s, mission_end_wall_s - 0.2);
  ASSERT_GT(window.size(), 1000u) << "truth.csv should hold ~100 rows per second of the window";
  Stats depth_error, heading_error;
  double min_rpm = 1e9;
  for (const auto& r : window) {
    depth_error.add(r.depth_m - kDepthRef_m);
    heading_error.add(wrap_deg(r.heading_deg - kHeadingRef_deg));
    min_rpm = std::min(min_rpm, r.rpm);
  }
  EXPECT_LE(depth_error.max_abs, kDepthTolerance_m) << "mean depth error " << depth_error.mean();
  EXPECT_LE(heading_error.max_abs, kHeadingTolerance_deg) << "mean heading error " << heading_error.mean();
  EXPECT_GT(min_rpm, 0.0);

  const auto mission = truth.between_wall(mission_start_wall_s, mission_end_wall_s);
  for (std::size_t fin = 0; fin < 4; ++fin) {
    double lo = 1e9, hi = -1e9;
    for (const auto& r : mission) lo = std::min(lo, r.fin_rad[fin]), hi = std::max(hi, r.fin_rad[fin]);
    EXPECT_GT(hi - lo, 0.5 * std::numbers::pi / 180.0) << "fin " << fin << " never moved";
  }
  std::printf("steady state (last %.0f s, truth): depth error mean %+.4f m, max |%.4f| m; heading error mean %+.3f deg, "
              "max |%.3f| deg; min rpm %.0f\n",
              kSteadyWindow_s, depth_error.mean(), depth_error.max_abs, heading_error.mean(), heading_error.max_abs, min_rpm);
}

// LBL: every range against the true geometry.
void expect_the_ranges_of_the_geometry(const std::vector<nlohmann::json>& ranges, const nlohmann::json& summary, const TruthLog& truth,
                                       const bridge::BridgeConfig& config) {
  const auto& env = config.simulation.environment;
  const auto& modem = config.devices.params<shim::MicroModemParams>("serial/umodem");
  const double sound_speed_m_s = env.sound_speed_m_s;
  const double range_sigma_m = sound_speed_m_s * modem.timing_noise_s / 2.0;  // one-way = round trip / 2
  const sim::Vector3 transducer_m(modem.transducer_x_m, modem.transducer_y_m, modem.transducer_z_m);
  // Expected pings: one every 3 s from the start (3.5 s would still pass), both transponders
  // answering each.
  const std::size_t min_ranges = 2 * static_cast<std::size_t>((kMissionDuration_s - 10.0) / 3.5);
  EXPECT_GE(ranges.size(), min_ranges) << summary.dump(2);
  Stats at_ping_error, two_leg_error;
  for (const auto& range : ranges) {
    const double t_ping_s = range["t_wall_ping"], travel_time_s = range["travel_time_s"], range_m = range["range_m"];
    const int reply_hz = range["reply_hz"];
    const sim::LblBeacon* beacon = nullptr;
    for (const auto& b : env.lbl_beacons)
      if (b.id >= 0 && b.id < shim::kMicroModemBeaconSlots &&
          std::lround(modem.beacon_reply_hz[static_cast<std::size_t>(b.id)]) == reply_hz)
        beacon = &b;
    ASSERT_NE(beacon, nullptr) << "no beacon answers " << reply_hz << " Hz";
    const TruthRow& at_query = truth.nearest_wall(t_ping_s);
    const double round_trip_s = 2.0 * travel_time_s + modem.transponder_turnaround_s;
    const TruthRow& at_arrival = truth.nearest_wall(t_ping_s + round_trip_s);
    const double speed_m_s = std::hypot(at_query.u_m_s, at_query.v_m_s, at_query.w_m_s);
    const double expected_m = distance_m(body_point_ned(at_query, transducer_m), beacon->position_ned_m);
    // The modem reports the mean of the outbound and the return leg.
    const double two_leg_m = 0.5 * (expected_m + distance_m(body_point_ned(at_arrival, transducer_m), beacon->position_ned_m));
    const double noise_m = kRangeSigmas * range_sigma_m + 0.5 * kTravelTimeQuantum_s * sound_speed_m_s;
    // Against the truth at the ping: the vehicle moves while the sound travels.
    EXPECT_NEAR(range_m, expected_m, noise_m + speed_m_s * (round_trip_s + kPingTimeSlop_s))
        << "beacon " << beacon->id << " pinged at " << std::fixed << t_ping_s;
    // Against the mean of the outbound and return legs (what a modem measures): noise only.
    EXPECT_NEAR(range_m, two_leg_m, noise_m + speed_m_s * kPingTimeSlop_s)
        << "beacon " << beacon->id << " pinged at " << std::fixed << t_ping_s;
    at_ping_error.add(range_m - expected_m);
    two_leg_error.add(range_m - two_leg_m);
  }

  std::printf("LBL: %zu ranges; sigma %.4f m; error vs truth at the ping mean %+.4f m, std %.4f m, max |%.4f| m; "
              "vs the two-leg geometry mean %+.4f m, std %.4f m, rms %.4f m, max |%.4f| m\n",
              ranges.size(), range_sigma_m, at_ping_error.mean(), at_ping_error.std_dev(), at_ping_error.max_abs,
              two_leg_error.mean(), two_leg_error.std_dev(), two_leg_error.rms(), two_leg_error.max_abs);
}

TEST(SerialClosedLoop, DivesToThreeMetresAndHoldsHeadingThroughTheSerialTwins) {
  const std::string dir = ::testing::TempDir() + "/lauv-e2e-serial-closed-loop";
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string tty = dir + "/tty", run = dir + "/run", onboard_log = dir + "/onboard.jsonl";
  const std::string config_file = source_path("config/lauv.yaml");
  const std::vector<std::string> sets = {"devices_on=serial", "serial.tty_dir=" + tty, "serial.devices.gps.enabled=false"};

  // The geometry and noise the bridge runs with, from the same config and overrides.
  std::vector<bridge::ConfigOverride> overrides;
  for (const auto& s : sets) overrides.push_back(bridge::parse_override(s));
  const bridge::BridgeConfig config = bridge::load_bridge_config(config_file, overrides);
  const auto& env = config.simulation.environment;
  const double declination_deg = std::atan2(env.magnetic_field_ned_T.y(), env.magnetic_field_ned_T.x()) * 180.0 / std::numbers::pi;
  ASSERT_GE(env.lbl_beacons.size(), 2u);

  BridgeRunOptions bridge_run;
  bridge_run.config = config_file;
  bridge_run.can_interface = "";
  bridge_run.sets = sets;
  bridge_run.extra = {"--realtime"};
  BridgeRun bridge(ExistingFolder{dir}, bridge_run);

  std::vector<std::string> onboard_argv = {binary_path("lauv-onboard-serial"), "--tty-dir", tty, "--umodem",
                                           "--depth", std::to_string(kDepthRef_m), "--speed", std::to_string(kSpeed_m_s),
                                           "--heading", std::to_string(kHeadingRef_deg),
                                           "--duration", std::to_string(kMissionDuration_s),
                                           "--declination-deg", std::to_string(declination_deg),
                                           "--metrics-window", std::to_string(kSteadyWindow_s),
                                           "--log", onboard_log, "--quiet"};
  for (const auto& w : split_words(std::getenv("LAUV_SERIAL_CLOSED_LOOP_EXTRA_ARGS"))) onboard_argv.push_back(w);
  ChildProcess onboard(onboard_argv, dir + "/onboard.out");
  const int onboard_status = onboard.wait(kMissionDuration_s + 40.0);
  const int bridge_status = bridge.stop();
  ASSERT_EQ(onboard_status, 0) << read_file(dir + "/onboard.out") << read_file(dir + "/bridge.out");
  ASSERT_EQ(bridge_status, 0) << read_file(dir + "/bridge.out");

  // --- the on-board side's record ---------------------------------------------------------
  double mission_start_wall_s = 0.0, mission_end_wall_s = 0.0;
  std::vector<nlohmann::json> ranges;
  nlohmann::json summary;
  for (const auto& line : read_json_lines(onboard_log)) {
    const std::string type = line["type"];
    if (type == "mission" && line["event"] == "start") mission_start_wall_s = line["t_wall"];
    if (type == "mission" && line["event"] == "completed") mission_end_wall_s = line["t_wall"];
    if (type == "lbl_range") ranges.push_back(line);
    if (type == "summary") summary = line;
  }
  ASSERT_GT(mission_start_wall_s, 0.0) << read_file(dir + "/onboard.out");
  ASSERT_GT(mission_end_wall_s, mission_start_wall_s + kMissionDuration_s - 1.0);

  // --- what the vehicle really did ------------------------------------------------------------
  const TruthLog truth = TruthLog::load(run + "/truth.csv");
  ASSERT_FALSE(truth.empty());
  ASSERT_NO_FATAL_FAILURE(expect_the_dive_and_the_heading_held(truth, mission_start_wall_s, mission_end_wall_s));
  ASSERT_NO_FATAL_FAILURE(expect_the_ranges_of_the_geometry(ranges, summary, truth, config));
  std::printf("on-board summary: %s\n", summary.dump().c_str());
}

}  // namespace
}  // namespace lauv::test
