// The WHOI Micro-Modem (LBL) through its pty, this test process playing DUNE's driver from
// micromodem-lbl.md alone: the five NVRAM parameters, then three transponder pings and a range
// report; the echoes judged for latency and pacing, the travel times against the geometry of
// truth.csv and the beacons, the listening windows and heartbeats on the daemon's clock
// (serial_driver_checks.h says how).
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

#include "micromodem_twin.h"
#include "nmea_replies.h"
#include "pty_driver.h"
#include "run_logs.h"
#include "bridge_run.h"
#include "serial_driver_checks.h"
#include "truth_log.h"

namespace lauv::test {
namespace {

struct Sent {
  std::string text;
  double t_wall_s;
};

// 2. The configuration, then the ping cycle; report: the range report sent after the first ping.
void configure_then_ping(int fd, StampedStream& stream, std::vector<Sent>& sent, std::string& report) {
  const auto send = [&](const std::string& line) {
    sent.push_back({line, write_all(fd, line)});
    return sent.back().t_wall_s;
  };
  // 2. The five NVRAM parameters, in order, each followed by a fixed 4 s listening window.
  const char* config[] = {"$CCCFG,SRC,1*31\r\n", "$CCCFG,NRV,0*38\r\n", "$CCCFG,CTO,10*1B\r\n", "$CCCFG,TAT,20*01\r\n",
                          "$CCCFG,XST,0*2D\r\n"};
  for (const char* line : config) {
    send(line);
    stream.add(read_chunks_for(fd, 4.0));
  }
  // Ping cycle: benthos1 and benthos2 (25000 and 27000 Hz replies) every 3 s + 0.5 s of
  // blocking; a range report for beacon 0 after the first ping.
  // The fact a driver waits for: the line it expects has come in whole (not a fixed window).
  const auto read_until_heard = [&](const std::string& prefix, std::size_t from, double timeout_s) {
    const double give_up = wall_now_s() + timeout_s;
    const auto heard = [&] {
      const auto at = stream.bytes.find(prefix, from);
      return at != std::string::npos && stream.bytes.find("\r\n", at) != std::string::npos;
    };
    while (!heard() && wall_now_s() < give_up) stream.add(read_chunks_for(fd, 0.05));
    EXPECT_TRUE(heard()) << "no " << prefix << " line";
  };
  const double t_pings = wall_now_s();
  for (int ping = 0; ping < 3; ++ping) {
    while (wall_now_s() < t_pings + 3.5 * ping) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const std::size_t from = stream.bytes.size();
    send("$CCPNT,26000,5,5,2000,25000,27000,0,0,1\r\n");
    read_until_heard("$SNTTA", from, 2.3 + kReplyTimeout_s);
    if (ping == 0) {
      // The range of beacon 0 from the $SNTTA just heard, as DUNE reports it (integer metres).
      std::vector<std::string> problems;
      for (const auto& l : nmea_lines(stream, problems)) {
        const auto f = fields_of(l.text);
        if (f[0] == "SNTTA" && f.size() >= 2 && !f[1].empty())
          report = with_checksum(fmt::format("CCMUC,1,15,{:04X}", 0x1000 | static_cast<int>(std::strtod(f[1].c_str(), nullptr) * 1500.0)));
      }
      ASSERT_FALSE(report.empty());
      const std::size_t report_from = stream.bytes.size();
      send(report);
      read_until_heard("$CATXF", report_from, 1.4 + kReplyTimeout_s);
    }
  }
  stream.add(read_chunks_for(fd, 0.2));
}

// Each command: the modem's lines between it and the next command.
std::vector<NmeaLine> replies_to(const std::vector<NmeaLine>& lines, const std::vector<Sent>& sent, std::size_t k) {
  std::vector<NmeaLine> out;
  const double until = k + 1 < sent.size() ? sent[k + 1].t_wall_s : 1e300;
  for (const auto& l : lines)
    if (l.first_byte_s > sent[k].t_wall_s && l.first_byte_s < until && l.text.rfind("$CAREV,", 0) != 0) out.push_back(l);
  return out;
}

void expect_the_configuration_echoed(const std::vector<NmeaLine>& lines, const std::vector<Sent>& sent, TimingStats& stats) {
  for (std::size_t k = 0; k < 5; ++k) {
    const auto r = replies_to(lines, sent, k);
    ASSERT_EQ(r.size(), 1u) << sent[k].text;
    // The echo $CACFG with the same name and value (vector 2-3).
    std::string expected = sent[k].text.substr(0, sent[k].text.find('*'));
    expected.replace(1, 2, "CA");
    EXPECT_EQ(r[0].text.substr(0, r[0].text.find('*')), expected);
    const ReplyTiming t{sent[k].t_wall_s, r[0].first_byte_s, r[0].last_byte_s, r[0].bytes};
    stats.check_latency(t, expected);
    stats.check_pacing(t, expected);
  }
}

void expect_the_ranges_of_the_geometry(const std::vector<NmeaLine>& lines, const std::vector<Sent>& sent, const std::string& report,
                                       const TruthLog& truth, TimingStats& stats) {
  const auto& cfg = shipped_config();
  // Geometry: slant range from the transducer (the CB plus its offset) to each beacon.
  const auto& umodem = cfg.devices.params<shim::MicroModemParams>("serial/umodem");
  const auto range_to = [&](int beacon_id, const TruthRow& r) {
    for (const auto& b : cfg.simulation.environment.lbl_beacons)
      if (b.id == beacon_id) {
        const double psi = r.heading_deg / kDegPerRad;  // afloat: roll and pitch are small; the offset is 0 on the LAUV
        const double n = r.x_m + std::cos(psi) * umodem.transducer_x_m - std::sin(psi) * umodem.transducer_y_m;
        const double e = r.y_m + std::sin(psi) * umodem.transducer_x_m + std::cos(psi) * umodem.transducer_y_m;
        const double d = r.depth_m + umodem.transducer_z_m;
        return std::hypot(b.position_ned_m.x() - n, b.position_ned_m.y() - e, b.position_ned_m.z() - d);
      }
    return std::nan("");
  };
  int pings_checked = 0;
  for (std::size_t k = 5; k < sent.size(); ++k) {
    const auto r = replies_to(lines, sent, k);
    if (sent[k].text.rfind("$CCMUC", 0) == 0) {
      // Range report: the echo, $CATXP and $CATXF, all within 1.4 s (vector 12).
      ASSERT_EQ(r.size(), 3u);
      EXPECT_EQ(r[0].text.substr(0, r[0].text.find('*')), "$CAMUC" + report.substr(6, report.find('*') - 6));
      EXPECT_EQ(fields_of(r[1].text)[0], "CATXP");
      EXPECT_EQ(fields_of(r[2].text)[0], "CATXF");
      // "All within 1.4 s": in virtual time below.
      stats.check_latency({sent[k].t_wall_s, r[0].first_byte_s, r[0].last_byte_s, r[0].bytes}, "CAMUC");
      continue;
    }
    ASSERT_EQ(r.size(), 2u) << sent[k].text;
    // $SNPNT at once (vector 5), $SNTTA after the 2 s listening window: 2.0-2.3 s.
    EXPECT_EQ(r[0].text.substr(0, r[0].text.find('*')), "$SNPNT,26000,5,5,2000,25000,27000,0,0,1");
    stats.check_latency({sent[k].t_wall_s, r[0].first_byte_s, r[0].last_byte_s, r[0].bytes}, "SNPNT");
    stats.check_pacing({sent[k].t_wall_s, r[0].first_byte_s, r[0].last_byte_s, r[0].bytes}, "SNPNT");
    const auto f = fields_of(r[1].text);
    ASSERT_EQ(f.size(), 6u) << r[1].text;
    ASSERT_EQ(f[0], "SNTTA");
    EXPECT_GE(r[1].first_byte_s - sent[k].t_wall_s, 2.0);
    // At most 2.3 s: in virtual time below.
    EXPECT_TRUE(f[3].empty() && f[4].empty()) << "channels C and D have no transponder";
    for (int beacon = 0; beacon < 2; ++beacon) {
      ASSERT_FALSE(f[1 + static_cast<std::size_t>(beacon)].empty()) << r[1].text;
      const double measured_m = std::strtod(f[1 + static_cast<std::size_t>(beacon)].c_str(), nullptr) * 1500.0;  // DUNE's c
      // The vehicle during the acoustic exchange (a few tenths of a second after the query).
      const Envelope geometry = envelope(truth, sent[k].t_wall_s, sent[k].t_wall_s + 0.5,
                                         [&](const TruthRow& row) { return range_to(beacon, row); });
      // 4-decimal travel time: +-0.075 m; detection jitter 20 us: 0.015 m per sigma.
      EXPECT_LE(geometry.distance(measured_m), 0.075 + 5 * 0.015 + 0.02)
          << "beacon " << beacon << ": " << measured_m << " m vs geometry [" << geometry.lo << ", " << geometry.hi << "]";
      stats.value_error(geometry.distance(measured_m));
    }
    ++pings_checked;
  }
  EXPECT_EQ(pings_checked, 3);
}

// The daemon's virtual time (serial-umodem.log): $SNTTA 2.0-2.3 s after each $CCPNT was
// taken in, the range report's $CATXF within 1.4 s, $CAREV at least every 10 s.
void expect_the_timing_in_virtual_time(const BridgeRun& run, std::size_t revs_read) {
  const StampedStream modem = logged_stream(run.run_path("serial-umodem.log"), true);
  const StampedStream driver = logged_stream(run.run_path("serial-umodem.log"), false);
  const auto pings = logged_line_starts(driver, "$CCPNT,");
  const auto sntta = logged_line_starts(modem, "$SNTTA,");
  ASSERT_EQ(pings.size(), 3u);
  for (double t_ping : pings) {
    const double t_reply = first_after(sntta, t_ping);
    ASSERT_GE(t_reply, 0.0) << "no $SNTTA after the $CCPNT at t_sim " << t_ping;
    EXPECT_GE(t_reply - t_ping, 2.0) << "t_sim " << t_ping;
    EXPECT_LE(t_reply - t_ping, 2.3 + kVirtualTimeSlack_s) << "t_sim " << t_ping;
  }
  const auto mucs = logged_line_starts(driver, "$CCMUC,");
  ASSERT_EQ(mucs.size(), 1u);
  const double t_txf = first_after(logged_line_starts(modem, "$CATXF,"), mucs.front());
  ASSERT_GE(t_txf, 0.0);
  EXPECT_LE(t_txf - mucs.front(), 1.4 + kVirtualTimeSlack_s);
  const auto logged_revs = logged_line_starts(modem, "$CAREV,");
  ASSERT_GE(logged_revs.size(), revs_read);
  for (std::size_t i = 1; i < logged_revs.size(); ++i)
    EXPECT_LE(logged_revs[i] - logged_revs[i - 1], 10.0 + kVirtualTimeSlack_s) << "$CAREV " << i;
}

TEST(SerialDevicesEndToEnd, MicroModemConfigurationThenTransponderPingsMatchGeometry) {
  BridgeRun run("lauv-e2e-serial-umodem", {.devices = {"umodem"}});
  // micromodem-lbl.md: "A real modem echoes each command in well under 100 ms."
  TimingStats stats("umodem", 19200, 0.100);
  const int fd = open_like_a_driver(run.tty("umodem"), B19200);
  ASSERT_GE(fd, 0) << run.output();
  run.wait_past_boot(0.5);
  flush_input(fd);  // 1. DUNE flushes at open
  StampedStream stream;
  std::vector<Sent> sent;
  std::string report;
  ASSERT_NO_FATAL_FAILURE(configure_then_ping(fd, stream, sent, report));
  ::close(fd);
  const TruthLog truth = run.stop_and_read_truth();
  ASSERT_FALSE(truth.empty());

  std::vector<std::string> problems;
  const auto lines = nmea_lines(stream, problems);
  EXPECT_TRUE(problems.empty()) << fmt::format("{}", fmt::join(problems, "\n"));
  ASSERT_NO_FATAL_FAILURE(expect_the_configuration_echoed(lines, sent, stats));
  ASSERT_NO_FATAL_FAILURE(expect_the_ranges_of_the_geometry(lines, sent, report, truth, stats));
  // The heartbeat keeps DUNE's 15 s line watchdog quiet: $CAREV at least every 10 s.
  std::vector<double> revs;
  for (const auto& l : lines)
    if (l.text.rfind("$CAREV,", 0) == 0) revs.push_back(l.first_byte_s);
  ASSERT_GE(revs.size(), 5u);
  ASSERT_NO_FATAL_FAILURE(expect_the_timing_in_virtual_time(run, revs.size()));
  stats.expect_latency(8);
  stats.expect_long_replies(8);
  expect_paced_in_log(run, "serial-umodem.log", 19200, false, 8);
  std::printf("%s (range error in m)\n", stats.summary().c_str());
  const std::string decoded = run.run_file("serial-umodem.decoded.log");
  EXPECT_NE(decoded.find("D>dev $CCCFG,SRC,1*31 config SRC=1"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D $SNTTA,"), std::string::npos);
  EXPECT_NE(decoded.find(" ranges "), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
