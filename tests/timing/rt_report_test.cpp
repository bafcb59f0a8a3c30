// tools/rt-report as a user runs it: a short serial phase (host, no CAN kernel needed) must
// produce a well-formed report with real counts. Latencies are measurements, not verdicts:
// nothing here asserts how small they are (that belongs in the report, not in a test).
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "child_process.h"
#include "run_command.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

void expect_quantiles(const nlohmann::json& m, const std::string& what) {
  ASSERT_TRUE(m.is_object()) << what;
  for (const char* k : {"p50_s", "p99_s", "max_s"}) {
    ASSERT_TRUE(m.contains(k) && m[k].is_number()) << what << ": " << k << " in " << m.dump();
    EXPECT_LE(m["p50_s"].get<double>(), m["p99_s"].get<double>()) << what;
    EXPECT_LE(m["p99_s"].get<double>(), m["max_s"].get<double>() + 1e-12) << what;
  }
}

TEST(RtReport, SerialPhaseWritesAReportWithCountsBesideCyclictest) {
  const std::string out = ::testing::TempDir() + "/lauv-rt-report-smoke";
  run_command("rm -rf " + out);
  const auto r = run_command(source_path("tools/rt-report") + " --duration 3 --phases serial --seed 7 --out " + out +
                             " --build " + std::string(LAUV_BINARY_DIR));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  // The human table names the rows.
  EXPECT_NE(r.out.find("serial: GX3 first byte - device latency"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cyclictest -i 1000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Hz of 50"), std::string::npos) << r.out;

  const auto report = nlohmann::json::parse(read_file(out + "/report.json"));
  EXPECT_EQ(report["format"], "lauv-hil rt-report 1");
  EXPECT_EQ(report["duration_s"], 3);
  EXPECT_EQ(report["seed"], 7);
  ASSERT_TRUE(report["phases"].contains("serial")) << report.dump();
  EXPECT_FALSE(report["phases"].contains("can"));
  const auto& s = report["phases"]["serial"];
  const auto& poller = s["poller"];
  EXPECT_EQ(poller["periods"], 150);  // 3 s at 50 Hz
  EXPECT_GT(poller["polls_answered"].get<int>(), 0) << poller.dump();
  EXPECT_EQ(poller["polls_sent"].get<int>() + poller["polls_skipped_reply_pending"].get<int>(), 150);
  EXPECT_GT(poller["answered_rate_hz"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(poller["device_latency_s"].get<double>(), 0.0005);  // the 3DM-GX3 twin's reply_latency_s (default)
  EXPECT_EQ(poller["first_byte_minus_device_latency"]["count"], poller["polls_answered"]);
  expect_quantiles(poller["first_byte_minus_device_latency"], "first byte");
  expect_quantiles(poller["whole_reply_latency"], "whole reply");
  EXPECT_GT(s["cyclictest"]["samples"].get<int>(), 0) << s.dump();
  expect_quantiles(s["cyclictest"], "cyclictest");
  EXPECT_GT(s["step_lateness"]["count"].get<int>(), 0);
  expect_quantiles(s["step_lateness"], "step lateness");
  EXPECT_GT(s["serial_send_lateness"]["count"].get<int>(), 0);
  EXPECT_TRUE(s["cpu_percent_of_core"].is_number());
  EXPECT_GE(s["cpu_percent_of_core"].get<double>(), 0.0);
}

TEST(RtReport, BadArgumentsExitTwoWithAMessage) {
  auto r = run_command(source_path("tools/rt-report") + " --phases serial,bogus");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown phase 'bogus'"), std::string::npos) << r.err;
  r = run_command(source_path("tools/rt-report") + " --duration 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--duration"), std::string::npos) << r.err;
  r = run_command(source_path("tools/rt-report") + " --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--phases"), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
