// The bridge's timing files: LatencyHistogram's bucket accessors, write_timing_files'
// timing.json / timing.csv, and the round trip through `lauv-hil jitter timing.json --json`.
#include "timing/timing_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analysis/timing_file.h"
#include "run_command.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::bridge {
namespace {

std::string fresh_dir(const std::string& name) { return lauv::test::fresh_test_dir("lauv-timing-" + name); }

using lauv::test::read_file;

TEST(LatencyHistogramBuckets, EdgesAreContiguousAndHitsSumToTheCount) {
  LatencyHistogram h;
  h.record(-1.0);
  h.record(2e-6);
  h.record(2e-6);
  h.record(0.5);
  h.record(3e4);
  EXPECT_EQ(LatencyHistogram::bucket_count(), 102);
  EXPECT_EQ(LatencyHistogram::bucket_lower_edge_s(0), 0.0);
  EXPECT_DOUBLE_EQ(LatencyHistogram::bucket_upper_edge_s(0), 1e-6);
  EXPECT_TRUE(std::isinf(LatencyHistogram::bucket_upper_edge_s(LatencyHistogram::bucket_count() - 1)));
  std::uint64_t sum = 0;
  for (int b = 0; b < LatencyHistogram::bucket_count(); ++b) {
    if (b > 0) {
      EXPECT_EQ(LatencyHistogram::bucket_lower_edge_s(b), LatencyHistogram::bucket_upper_edge_s(b - 1));
    }
    const std::uint64_t hits = h.bucket_hits(b);
    sum += hits;
    // Every recorded value lies in its bucket's edges.
    for (double v : {2e-6, 0.5}) {
      if (v >= LatencyHistogram::bucket_lower_edge_s(b) && v < LatencyHistogram::bucket_upper_edge_s(b)) {
        EXPECT_GE(hits, 1u) << v;
      }
    }
  }
  EXPECT_EQ(sum, h.count());
  EXPECT_EQ(h.bucket_hits(0), 1u);
  EXPECT_EQ(h.bucket_hits(LatencyHistogram::bucket_count() - 1), 1u);
  EXPECT_EQ(h.bucket_hits(-1), 0u);
  EXPECT_EQ(h.bucket_hits(LatencyHistogram::bucket_count()), 0u);
}

// A run that falls behind (a world at --speedup beyond the CPU) is late by a spread of
// seconds: its quantiles are read from their buckets, not all answered with the maximum.
TEST(LatencyHistogramBuckets, LatenessOfSecondsToMinutesHasItsOwnQuantiles) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.record(0.12 * i);  // 0.12 .. 120 s, growing like a run behind
  EXPECT_DOUBLE_EQ(h.max_s(), 120.0);
  EXPECT_GE(h.quantile_s(0.5), 60.0);
  EXPECT_LE(h.quantile_s(0.5), 60.0 * 1.26);
  EXPECT_LT(h.quantile_s(0.5), h.max_s());
  EXPECT_GE(h.quantile_s(0.99), 118.8);
  EXPECT_LE(h.quantile_s(0.99), h.max_s());
}

struct TwoMetrics {
  LatencyHistogram lateness;
  LatencyHistogram compute;
  TwoMetrics() {
    for (int i = 0; i < 98; ++i) lateness.record(50e-6);
    lateness.record(2e-3);
    lateness.record(1.5e4);  // overflow bucket
    for (int i = 0; i < 10; ++i) compute.record(20e-6);
  }
};

TEST(TimingReport, WritesJsonAndCsvWithNonEmptyBucketsOnly) {
  const std::string dir = fresh_dir("write");
  TwoMetrics m;
  write_timing_files(dir, {{"step_lateness", &m.lateness}, {"step_compute", &m.compute}}, {{"steps", 100}, {"overruns", 2}});
  const auto j = nlohmann::json::parse(read_file(dir + "/timing.json"));
  ASSERT_TRUE(j["metrics"].is_object());
  ASSERT_EQ(j["metrics"].size(), 2u);
  const auto& lateness = j["metrics"]["step_lateness"];
  EXPECT_EQ(lateness["unit"], "s");
  EXPECT_EQ(lateness["count"], 100);
  EXPECT_DOUBLE_EQ(lateness["mean_s"].get<double>(), m.lateness.mean_s());
  EXPECT_DOUBLE_EQ(lateness["p50_s"].get<double>(), m.lateness.quantile_s(0.5));
  EXPECT_DOUBLE_EQ(lateness["p99_s"].get<double>(), m.lateness.quantile_s(0.99));
  EXPECT_DOUBLE_EQ(lateness["p999_s"].get<double>(), m.lateness.quantile_s(0.999));
  EXPECT_DOUBLE_EQ(lateness["max_s"].get<double>(), 1.5e4);
  ASSERT_EQ(lateness["buckets"].size(), 3u);  // 50 us, 2 ms, >= 1e4 s
  EXPECT_EQ(lateness["buckets"][0]["count"], 98);
  EXPECT_LE(lateness["buckets"][0]["lower_s"].get<double>(), 50e-6);
  EXPECT_GT(lateness["buckets"][0]["upper_s"].get<double>(), 50e-6);
  EXPECT_EQ(lateness["buckets"][1]["count"], 1);
  EXPECT_DOUBLE_EQ(lateness["buckets"][2]["lower_s"].get<double>(), 1e4);
  EXPECT_TRUE(lateness["buckets"][2]["upper_s"].is_null());
  EXPECT_EQ(j["counters"]["steps"], 100);
  EXPECT_EQ(j["counters"]["overruns"], 2);

  const std::string csv = read_file(dir + "/timing.csv");
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "metric,lower_s,upper_s,count");
  int rows = 0;
  std::uint64_t lateness_sum = 0;
  while (std::getline(lines, line)) {
    ++rows;
    if (line.rfind("step_lateness,", 0) == 0) lateness_sum += std::stoull(line.substr(line.rfind(',') + 1));
  }
  EXPECT_EQ(rows, 4);  // 3 + 1 buckets
  EXPECT_EQ(lateness_sum, 100u);
  EXPECT_NE(csv.find("step_lateness,10000,inf,1\n"), std::string::npos) << csv;
}

TEST(TimingReport, RejectsNullAndDuplicateMetrics) {
  const std::string dir = fresh_dir("reject");
  LatencyHistogram h;
  EXPECT_THROW(write_timing_files(dir, {{"a", nullptr}}, {}), std::invalid_argument);
  EXPECT_THROW(write_timing_files(dir, {{"a", &h}, {"a", &h}}, {}), std::invalid_argument);
  EXPECT_THROW(write_timing_files(dir, {{"", &h}}, {}), std::invalid_argument);
  EXPECT_THROW(write_timing_files("/nonexistent/folder", {{"a", &h}}, {}), std::runtime_error);
}

TEST(TimingReport, RoundTripThroughLauvHilJitter) {
  const std::string dir = fresh_dir("roundtrip");
  TwoMetrics m;
  write_timing_files(dir, {{"step_lateness", &m.lateness}, {"step_compute", &m.compute}}, {{"steps", 100}});
  for (const std::string& input : {dir + "/timing.json", dir}) {  // the file, or the run folder
    const auto r = test::run_command(test::binary_path("lauv-hil") + " jitter " + input + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["kind"], "bridge_timing");
    EXPECT_EQ(j["format"], "timing.json");
    const auto& lateness = j["metrics"]["step_lateness"];
    EXPECT_EQ(lateness["count"], 100);
    EXPECT_DOUBLE_EQ(lateness["p99_s"].get<double>(), m.lateness.quantile_s(0.99));
    EXPECT_DOUBLE_EQ(lateness["max_s"].get<double>(), 1.5e4);
    EXPECT_EQ(lateness["buckets"].size(), 3u);
    EXPECT_TRUE(lateness["buckets"][2]["upper_s"].is_null());
    EXPECT_EQ(j["metrics"]["step_compute"]["count"], 10);
    EXPECT_EQ(j["counters"]["steps"], 100);
  }
  const auto table = test::run_command(test::binary_path("lauv-hil") + " jitter " + dir + "/timing.json");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("step_lateness"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("15000000.000"), std::string::npos) << table.out;  // max in ms
  EXPECT_NE(table.out.find("steps=100"), std::string::npos) << table.out;
}

// A run with the bus model: each ID's measured response time beside the DBC's analytic bound;
// one above it is flagged (here the heartbeat, 9 ms against its ~5 ms bound).
TEST(TimingReport, TheBusModelsResponseTimesStandBesideTheirBounds) {
  const std::string dir = fresh_dir("bus");
  std::ofstream(dir + "/timing.json") << R"({"kind": "bridge_timing", "metrics": {"step_lateness": {"count": 1, "mean_s": 0,
    "p50_s": 0, "p99_s": 0, "p999_s": 0, "max_s": 0}}, "counters": {"steps": 10, "can_bus_timing": {"mode": "classic",
    "bit_rate_bps": 500000, "load": 0.064, "max_load_100ms": 0.08, "error_frames": 3,
    "ids": {"0x020": {"frames": 500, "queueing_mean_s": 1e-5, "queueing_max_s": 3e-4, "response_p50_s": 2.5e-4,
                      "response_p99_s": 5e-4, "response_max_s": 5.6e-4, "errors": 0},
            "0x704": {"frames": 10, "queueing_mean_s": 1e-3, "queueing_max_s": 8e-3, "response_p50_s": 1e-3,
                      "response_p99_s": 9e-3, "response_max_s": 9e-3, "errors": 3}},
    "nodes": [{"node": "DEPTH", "controller": true, "state": "error-active", "tec": 21, "rec": 0, "bus_off_count": 0},
              {"node": "faults", "controller": false, "state": "error-active", "tec": 0, "rec": 0, "bus_off_count": 0}]}}})";
  const auto table = test::run_command(test::binary_path("lauv-hil") + " jitter " + dir);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("CAN bus model (classic, 500000 bit/s): load 6.4 %, 100-ms peak 8.0 %, 3 error frames"),
            std::string::npos)
      << table.out;
  EXPECT_NE(table.out.find("AHRS_Euler"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("EXCEEDED"), std::string::npos) << table.out;
  EXPECT_EQ(table.out.find("can_bus_timing="), std::string::npos) << table.out;  // not dumped as a counter
  EXPECT_NE(table.out.find("DEPTH error-active (TEC 21, REC 0, 0 bus-off)"), std::string::npos) << table.out;
  EXPECT_EQ(table.out.find("faults error-active"), std::string::npos) << table.out;  // no controller of its own
  const auto r = test::run_command(test::binary_path("lauv-hil") + " jitter " + dir + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out)["bus_response"];
  ASSERT_EQ(j["ids"].size(), 2u);
  EXPECT_EQ(j["ids"][0]["name"], "AHRS_Euler");
  EXPECT_TRUE(j["ids"][0]["within_bound"].get<bool>());
  EXPECT_GT(j["ids"][0]["bound_s"].get<double>(), 5.6e-4);
  EXPECT_EQ(j["ids"][1]["name"], "DEPTH_Heartbeat");
  EXPECT_FALSE(j["ids"][1]["within_bound"].get<bool>());
  EXPECT_DOUBLE_EQ(j["jitter_s"].get<double>(), 0.0004);
  const auto bad = test::run_command(test::binary_path("lauv-hil") + " jitter " + dir + " --dbc /nonexistent.dbc");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--dbc:"), std::string::npos) << bad.err;
}

TEST(TimingReport, SummaryJsonOfOlderRunsIsReadToo) {
  const std::string dir = fresh_dir("summary");
  std::ofstream(dir + "/summary.json") << R"({"t_sim_s": 5.0, "steps": 500, "max_step_lateness_s": 0.004,
    "timing": {"step_lateness": {"count": 500, "mean_s": 1e-4, "p50_s": 5e-5, "p99_s": 1e-3, "p999_s": 3e-3, "max_s": 0.004}}})";
  const auto r = test::run_command(test::binary_path("lauv-hil") + " jitter " + dir + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "summary.json");
  EXPECT_DOUBLE_EQ(j["metrics"]["step_lateness"]["p99_s"].get<double>(), 1e-3);
  EXPECT_EQ(j["counters"]["steps"], 500);
}

TEST(TimingReport, MalformedTimingFileNamesTheKey) {
  EXPECT_THROW(analysis::parse_timing_document("[1,2]", "x.json"), analysis::TimingFileError);
  try {
    analysis::parse_timing_document(R"({"metrics": {"step_lateness": {"count": 3}}})", "x.json");
    FAIL() << "no error";
  } catch (const analysis::TimingFileError& e) {
    EXPECT_NE(std::string(e.what()).find("x.json: step_lateness: \"mean_s\""), std::string::npos) << e.what();
  }
  const std::string dir = fresh_dir("badjson");
  std::ofstream(dir + "/timing.json") << "{not json";
  const auto r = test::run_command(test::binary_path("lauv-hil") + " jitter " + dir + "/timing.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not JSON"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lauv::bridge
