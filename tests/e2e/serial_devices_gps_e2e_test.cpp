// The u-blox GPS through its pty, this test process playing DUNE's driver from gps-lc2m.md
// alone: the nine $PUBX,40 rate commands, then 14 s of epochs; the sentences judged for
// framing and pacing, the fix (time, position, height, accuracy) against truth.csv, the 1 Hz
// epochs on the daemon's clock (serial_driver_checks.h says how).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "nmea_gps_twin.h"
#include "nmea_replies.h"
#include "pty_driver.h"
#include "run_logs.h"
#include "bridge_run.h"
#include "serial_driver_checks.h"
#include "truth_log.h"

namespace lauv::test {
namespace {

struct EpochFindings {
  int fixes = 0;
  double first_fix_t_sim = -1, worst_horizontal_m = 0, worst_height_m = 0;
};

// Epochs: $GPVTG, $GPZDA, $PUBX,00 from lines[first], each against the truth.
void expect_the_epochs_of_the_truth(const std::vector<NmeaLine>& lines, std::size_t first, std::size_t epochs, const TruthLog& truth,
                                    TimingStats& stats, EpochFindings& found) {
  const auto& cfg = shipped_config();
  const auto& gps = cfg.simulation.sensors.gps;
  const auto& env = cfg.simulation.environment;
  const double utc_at_t0_s = cfg.devices.params<shim::NmeaGpsParams>("serial/gps").utc_at_t0_s;
  int& fixes = found.fixes;
  double &first_fix_t_sim = found.first_fix_t_sim, &worst_horizontal_m = found.worst_horizontal_m,
         &worst_height_m = found.worst_height_m;
  for (std::size_t e = 0; e < epochs; ++e) {
    const NmeaLine& vtg = lines[first + 3 * e];
    const NmeaLine& zda = lines[first + 3 * e + 1];
    const NmeaLine& pubx = lines[first + 3 * e + 2];
    ASSERT_EQ(vtg.text.rfind("$GPVTG,", 0), 0u) << vtg.text;
    ASSERT_EQ(zda.text.rfind("$GPZDA,", 0), 0u) << zda.text;
    ASSERT_EQ(pubx.text.rfind("$PUBX,00,", 0), 0u) << pubx.text;
    // One epoch per second, back to back on the wire at 57600 baud: judged below on the
    // daemon's clock (serial-gps.log); the pacing here, over all epochs.
    const ReplyTiming burst{vtg.first_byte_s, vtg.first_byte_s, pubx.last_byte_s, vtg.bytes + zda.bytes + pubx.bytes};
    stats.check_pacing(burst, fmt::format("epoch {}", e));
    // The epoch's UTC is whole seconds of the virtual clock; its sentences leave 50 ms later.
    const auto z = fields_of(zda.text);
    ASSERT_EQ(z.size(), 7u);
    EXPECT_EQ(z[2] + "/" + z[3] + "/" + z[4], "13/12/2026");
    const double utc_of_day = std::stod(z[1].substr(0, 2)) * 3600 + std::stod(z[1].substr(2, 2)) * 60 + std::stod(z[1].substr(4));
    EXPECT_DOUBLE_EQ(utc_of_day, std::round(utc_of_day));
    const double t_epoch_sim = utc_of_day - std::fmod(utc_at_t0_s, 86400.0);
    const TruthRow& at_epoch = truth.nearest_sim(t_epoch_sim + cfg.devices.params<shim::NmeaGpsParams>("serial/gps").output_latency_s);
    stats.check_latency({at_epoch.t_wall_s, vtg.first_byte_s, pubx.last_byte_s, burst.bytes}, fmt::format("epoch {}", e));
    const auto p = fields_of(pubx.text);
    ASSERT_EQ(p.size(), 21u) << pubx.text;
    const auto v = fields_of(vtg.text);
    if (p[8] == "NF") {
      EXPECT_EQ(p[18], "0") << "no fix: satellites 0 (DUNE drops the position)";
      EXPECT_EQ(v[1], "") << vtg.text;
      EXPECT_EQ(fixes, 0) << "the antenna stays dry: the fix is never lost";
      continue;
    }
    ++fixes;
    if (first_fix_t_sim < 0) first_fix_t_sim = t_epoch_sim;
    EXPECT_EQ(p[8], "G3");
    EXPECT_EQ(p[18], std::to_string(gps.satellites));
    EXPECT_EQ(v[9], "A");
    // Position: the antenna (lever arm through the attitude) on the flat earth around the origin.
    const TruthRow& r = truth.nearest_sim(t_epoch_sim);
    const double psi = r.heading_deg / kDegPerRad, theta = r.pitch_deg / kDegPerRad, phi = r.roll_deg / kDegPerRad;
    const auto& a = gps.antenna_position_m;
    const double north = r.x_m + std::cos(psi) * std::cos(theta) * a.x() - std::sin(psi) * a.y();
    const double east = r.y_m + std::sin(psi) * std::cos(theta) * a.x() + std::cos(psi) * a.y();
    const double antenna_depth = r.depth_m - std::sin(theta) * a.x() + std::cos(theta) * std::sin(phi) * a.y() +
                                 std::cos(theta) * std::cos(phi) * a.z();
    constexpr double kEarthRadius_m = 6378137.0;
    const double lat = (std::stod(p[3].substr(0, 2)) + std::stod(p[3].substr(2)) / 60.0) * (p[4] == "S" ? -1 : 1);
    const double lon = (std::stod(p[5].substr(0, 3)) + std::stod(p[5].substr(3)) / 60.0) * (p[6] == "W" ? -1 : 1);
    const double north_err = (lat - env.origin_latitude_deg) / kDegPerRad * kEarthRadius_m - north;
    const double east_err =
        (lon - env.origin_longitude_deg) / kDegPerRad * kEarthRadius_m * std::cos(env.origin_latitude_deg / kDegPerRad) - east;
    // 5 sigma of the receiver's 1.5 m noise per axis, plus its random walk.
    const double horizontal_tol_m = 5 * gps.horizontal_position_m.noise_std + 1.0;
    EXPECT_LE(std::abs(north_err), horizontal_tol_m) << pubx.text;
    EXPECT_LE(std::abs(east_err), horizontal_tol_m) << pubx.text;
    worst_horizontal_m = std::max({worst_horizontal_m, std::abs(north_err), std::abs(east_err)});
    stats.value_error(std::hypot(north_err, east_err));
    // Height above the ellipsoid: the sea surface's 52 m minus the antenna's depth (printed to 1 mm).
    const double height_err = std::stod(p[7]) - (cfg.devices.params<shim::NmeaGpsParams>("serial/gps").sea_surface_height_m - antenna_depth);
    EXPECT_LE(std::abs(height_err), 0.01) << pubx.text;
    worst_height_m = std::max(worst_height_m, std::abs(height_err));
    EXPECT_NEAR(std::stod(p[9]), std::max(0.5, std::sqrt(2.0) * gps.horizontal_position_m.noise_std), 0.051);  // hAcc
  }
}

// On the daemon's clock (serial-gps.log): an epoch every second, and each epoch's three
// sentences back to back (the last byte leaves within the burst's wire time + a step).
void expect_epochs_at_1_hz_in_virtual_time(const BridgeRun& run, std::size_t epochs, int baud) {
  const StampedStream logged = logged_stream(run.run_path("serial-gps.log"), true);
  const auto vtg_starts = logged_line_starts(logged, "$GPVTG,");
  // (Once, at load 11, this log read back 10 epochs where the driver had read 14.)
  EXPECT_GE(vtg_starts.size(), epochs) << "serial-gps.log holds fewer epochs than the driver read";
  expect_periodic(vtg_starts, 1.0, "epoch");
  const auto vtg_at = line_positions(logged, "$GPVTG,");
  for (std::size_t e = 0; e < vtg_at.size(); ++e) {
    const auto pubx_at = logged.bytes.find("$PUBX,00,", vtg_at[e]);
    const auto end = pubx_at == std::string::npos ? pubx_at : logged.bytes.find("\r\n", pubx_at);
    if (end == std::string::npos) break;  // the run stopped mid-epoch
    const double wire_s = static_cast<double>(end + 2 - vtg_at[e]) * byte_time_s(baud);
    EXPECT_LE(logged.t[end + 1] - logged.t[vtg_at[e]], wire_s + kVirtualTimeSlack_s) << "epoch " << e;
  }
}

TEST(SerialDevicesEndToEnd, GpsRateCommandsThenEpochsAt1HzWithTheFixAtTheSurface) {
  BridgeRun run("lauv-e2e-serial-gps", {.devices = {"gps"}});
  const int baud = 57600;  // the vehicle's wiring (gps-lc2m.ini)
  TimingStats stats("gps", baud, 0.0);
  const int fd = open_like_a_driver(run.tty("gps"), B57600);
  ASSERT_GE(fd, 0) << run.output();
  flush_input(fd);
  // Activation: the nine $PUBX,40 lines back to back, no checksum, no reply expected.
  const char* rates[] = {"VTG,0,0,0,1,0,0", "ZDA,0,0,0,1,0,0", "00,0,0,0,1,0,0", "GLL,0,0,0,0,0,0", "GSA,0,0,0,0,0,0",
                         "GSV,0,0,0,0,0,0", "RMC,0,0,0,0,0,0", "GGA,0,0,0,0,0,0", "GLL,0,0,0,0,0,0"};
  std::string activation;
  for (const char* r : rates) activation += fmt::format("$PUBX,40,{}\r\n", r);
  write_all(fd, activation);
  // Boot (1 s) + 3 s dry before the first fix + 10 s of epochs.
  StampedStream stream;
  stream.add(read_chunks_for(fd, 14.5));
  ::close(fd);
  const TruthLog truth = run.stop_and_read_truth();
  ASSERT_FALSE(truth.empty());

  std::vector<std::string> problems;
  const auto lines = nmea_lines(stream, problems);
  EXPECT_TRUE(problems.empty()) << fmt::format("{}", fmt::join(problems, "\n"));
  // Epochs: $GPVTG, $GPZDA, $PUBX,00 in that order and nothing else (no reply to PUBX,40).
  std::size_t first = 0;
  while (first < lines.size() && lines[first].text.rfind("$GPVTG,", 0) != 0) ++first;
  ASSERT_LE(first, 2u) << "lines before the first epoch";
  const std::size_t epochs = (lines.size() - first) / 3;
  ASSERT_GE(epochs, 13u);
  EpochFindings found;
  ASSERT_NO_FATAL_FAILURE(expect_the_epochs_of_the_truth(lines, first, epochs, truth, stats, found));
  const auto& gps = shipped_config().simulation.sensors.gps;
  // The antenna is dry from the start: the first fix after the 3 s reacquisition time.
  EXPECT_GE(found.fixes, 9);
  EXPECT_GE(found.first_fix_t_sim, gps.reacquire_time_s - 1e-9);
  EXPECT_LE(found.first_fix_t_sim, gps.reacquire_time_s + 1.0 + 1e-9);
  ASSERT_NO_FATAL_FAILURE(expect_epochs_at_1_hz_in_virtual_time(run, epochs, baud));
  stats.expect_long_replies(13);
  expect_paced_in_log(run, "serial-gps.log", baud, false, 13);
  std::printf("%s (epoch: latency vs truth wall time of the epoch + 50 ms; horizontal error in m); worst height error %.4f m, "
              "worst axis %.2f m, first fix at t_sim %.1f s\n",
              stats.summary().c_str(), found.worst_height_m, found.worst_horizontal_m, found.first_fix_t_sim);
  const std::string decoded = run.run_file("serial-gps.decoded.log");
  EXPECT_NE(decoded.find("D>dev $PUBX,40,VTG,0,0,0,1,0,0 rate VTG"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D $PUBX,00 fix G3 lat 41.18"), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
