// `lauv-hil jitter` as a user runs it: the JSON schema and values on a synthetic capture,
// the table, malformed lines, a missing file, bad arguments and the PNG plots.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/period_plots.h"
#include "logging/pcapng_blocks.h"
#include "run_command.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::test {
namespace {

std::string fresh_dir(const std::string& name) { return lauv::test::fresh_test_dir("lauv-jitter-" + name); }

using lauv::test::write_file;

// AHRS_Euler (0x020, 20 ms) for 1 s with frames 10 and 11 lost (one 60 ms gap) and one extra
// frame 3 ms after frame 30 (a burst); OBC_LblPingReq (0x012) / LBL_Range (0x060) pairs with
// 4 ms latency; an ID the DBC does not know (0x7AB).
std::string synthetic_capture() {
  std::string text = "# synthetic capture\n";
  const long long t0_us = 1702450000000000;
  auto line = [&](long long t_us, const std::string& frame) {
    text += fmt::format("({}.{:06d}) vcan0 {}\n", t_us / 1000000, t_us % 1000000, frame);
  };
  for (int i = 0; i <= 50; ++i) {
    if (i == 10 || i == 11) continue;
    line(t0_us + i * 20000, "020#0011223344556677");
    if (i == 30) line(t0_us + i * 20000 + 3000, "020#0011223344556677");
  }
  for (int i = 0; i < 4; ++i) {
    line(t0_us + 100000 + i * 200000, "012#00000000");
    line(t0_us + 104000 + i * 200000, "060#0000000000000000");
  }
  line(t0_us + 500, "7AB#");
  line(t0_us + 900500, "7AB#");
  return text;
}

const nlohmann::json* find_message(const nlohmann::json& report, const std::string& id_hex) {
  for (const auto& m : report["messages"]) {
    if (m["id_hex"] == id_hex) return &m;
  }
  return nullptr;
}

std::string jitter(const std::string& args) { return binary_path("lauv-hil") + " jitter " + args; }

TEST(JitterCli, JsonReportOfASyntheticCapture) {
  const std::string dir = fresh_dir("json");
  write_file(dir + "/can.log", synthetic_capture());
  const auto r = run_command(jitter(fmt::format("{}/can.log --dbc {} --json --pair OBC_LblPingReq:LBL_Range", dir,
                                                source_path("can-defs/lauv.dbc"))));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kind"], "can_capture");
  EXPECT_EQ(j["bitrate_bit_s"], 500000);  // the DBC's BS_
  EXPECT_EQ(j["capture"]["frames"], 49 + 1 + 8 + 2);
  EXPECT_EQ(j["capture"]["bad_lines"], 0);
  EXPECT_DOUBLE_EQ(j["capture"]["duration_s"].get<double>(), 1.0);
  for (const char* key : {"period", "stddev", "quantile", "gap", "burst", "frame_bits", "bus_load"}) {
    EXPECT_TRUE(j["definitions"].contains(key)) << key;
  }

  const auto* euler = find_message(j, "020");
  ASSERT_NE(euler, nullptr);
  EXPECT_EQ((*euler)["name"], "AHRS_Euler");
  EXPECT_EQ((*euler)["interface"], "vcan0");
  EXPECT_EQ((*euler)["id"], 32);
  EXPECT_EQ((*euler)["extended"], false);
  EXPECT_EQ((*euler)["count"], 50);
  EXPECT_DOUBLE_EQ((*euler)["nominal_period_s"].get<double>(), 0.020);
  EXPECT_EQ((*euler)["gaps"], 1);
  EXPECT_EQ((*euler)["missing_frames"], 2);
  EXPECT_EQ((*euler)["bursts"], 1);  // the 3 ms period (the 17 ms after it is no burst)
  const auto& p = (*euler)["period_s"];
  EXPECT_DOUBLE_EQ(p["min"].get<double>(), 0.003);
  EXPECT_DOUBLE_EQ(p["p50"].get<double>(), 0.020);
  EXPECT_DOUBLE_EQ(p["max"].get<double>(), 0.060);
  EXPECT_DOUBLE_EQ(p["mean"].get<double>(), 1.0 / 49);
  EXPECT_NEAR((*euler)["mean_error_percent"].get<double>(), (1.0 / 49 - 0.02) / 0.02 * 100, 1e-9);

  const auto* unknown = find_message(j, "7AB");
  ASSERT_NE(unknown, nullptr);
  EXPECT_TRUE((*unknown)["name"].is_null());
  EXPECT_TRUE((*unknown)["nominal_period_s"].is_null());
  EXPECT_TRUE((*unknown)["gaps"].is_null());
  EXPECT_DOUBLE_EQ((*unknown)["period_s"]["max"].get<double>(), 0.9);

  ASSERT_EQ(j["bus_load"].size(), 1u);
  const auto& load = j["bus_load"][0];
  EXPECT_EQ(load["interface"], "vcan0");
  EXPECT_EQ(load["frames"], 60);
  // 50 x 0x020 (8 bytes) + 4 x 0x060 (8 bytes): 135 bits; 4 x 0x012 (4 bytes): 95; 2 x 0x7AB (0): 55.
  EXPECT_EQ(load["bits"], 54 * 135 + 4 * 95 + 2 * 55);
  EXPECT_DOUBLE_EQ(load["average_percent"].get<double>(), (54.0 * 135 + 4 * 95 + 2 * 55) / 500000.0 * 100.0);

  ASSERT_EQ(j["pairs"].size(), 1u);
  const auto& pair = j["pairs"][0];
  EXPECT_EQ(pair["request"], "OBC_LblPingReq");
  EXPECT_EQ(pair["reply_id_hex"], "060");
  EXPECT_EQ(pair["requests"], 4);
  EXPECT_EQ(pair["answered"], 4);
  EXPECT_EQ(pair["unanswered"], 0);
  EXPECT_DOUBLE_EQ(pair["latency_s"]["p50"].get<double>(), 0.004);
  EXPECT_DOUBLE_EQ(pair["latency_s"]["max"].get<double>(), 0.004);
}

TEST(JitterCli, TableNamesMessagesAndTheBusLoad) {
  const std::string dir = fresh_dir("table");
  write_file(dir + "/can.log", synthetic_capture());
  const auto r = run_command(jitter(fmt::format("{}/can.log --dbc {} --bitrate 250000", dir, source_path("can-defs/lauv.dbc"))));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("AHRS_Euler"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("p99.9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bus load at 250000 bit/s"), std::string::npos) << r.out;
  // 20.000 ms nominal, 60.000 ms max on the AHRS_Euler row.
  const auto row = r.out.substr(r.out.find("AHRS_Euler"));
  EXPECT_NE(row.substr(0, row.find('\n')).find("60.000"), std::string::npos) << row;
}

TEST(JitterCli, MalformedLineNamesFileAndLineUnlessSkipped) {
  const std::string dir = fresh_dir("malformed");
  const std::string log = dir + "/bad.log";
  write_file(log, "(1.000000) vcan0 020#00\n(1.020000) vcan0 020#00\n(1.040000) vcan0 020#0\n(1.060000) vcan0 020#00\n");
  const auto r = run_command(jitter(log));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(log + ":3:"), std::string::npos) << r.err;
  const auto skipped = run_command(jitter(log + " --skip-bad --json"));
  ASSERT_EQ(skipped.exit_code, 0) << skipped.err;
  const auto j = nlohmann::json::parse(skipped.out);
  EXPECT_EQ(j["capture"]["bad_lines"], 1);
  EXPECT_EQ(j["capture"]["frames"], 3);
  ASSERT_EQ(j["capture"]["bad_line_examples"].size(), 1u);
  EXPECT_EQ(j["capture"]["bad_line_examples"][0].get<std::string>().rfind(log + ":3:", 0), 0u);
}

// candump -l -e: the controller's error frames among the data frames are counted, not an error.
TEST(JitterCli, CandumpErrorFramesAreCountedAsOtherFrames) {
  const std::string dir = fresh_dir("error-frames");
  const std::string log = dir + "/can.log";
  write_file(log, "(1.000000) can0 020#00\n(1.020000) can0 20000004#0004000000000000\n(1.020000) can0 020#00\n"
                  "(1.040000) can0 020#00\n(1.050000) can0 20000080#0000000000000000\n");
  const auto r = run_command(jitter(log + " --json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["capture"]["frames"], 3);
  EXPECT_EQ(j["capture"]["other_packets"], 2);
  EXPECT_EQ(j["capture"]["bad_lines"], 0);
  const auto table = run_command(jitter(log));
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("2 packets not CAN data frames"), std::string::npos) << table.out;
}

// A pcapng capture is told by its magic; a cut one names the file and the block's offset.
TEST(JitterCli, PcapngCaptureAndACutOne) {
  const std::string dir = fresh_dir("pcapng");
  std::string file;
  bridge::pcapng::append_section_header(file, "test");
  bridge::pcapng::append_can_interface(file, "vcan0", bridge::pcapng::kMicrosecondResolution);
  can::CanFrame f;
  f.id = 0x020;
  f.len = 8;
  for (int i = 0; i < 11; ++i)
    bridge::pcapng::append_can_packet(file, 0, 1700000000000000 + 20000ull * static_cast<unsigned>(i), f,
                                      bridge::pcapng::kDirectionOutbound, "");
  const std::size_t last_block = file.size() - 60;
  std::ofstream(dir + "/run.pcapng", std::ios::binary) << file;
  const auto r = run_command(jitter(dir + "/run.pcapng --json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["capture"]["format"], "pcapng");
  EXPECT_EQ(j["capture"]["frames"], 11);
  ASSERT_EQ(j["messages"].size(), 1u);
  EXPECT_DOUBLE_EQ(j["messages"][0]["period_s"]["mean"].get<double>(), 0.020);
  std::ofstream(dir + "/cut.pcapng", std::ios::binary) << file.substr(0, file.size() - 10);
  const auto cut = run_command(jitter(dir + "/cut.pcapng"));
  EXPECT_EQ(cut.exit_code, 1);
  EXPECT_EQ(cut.err, fmt::format("lauv-hil jitter: {}/cut.pcapng: byte offset {}: block type 0x00000006 of 60 bytes runs past the "
                                 "end of the file (50 bytes left): the file is cut\n",
                                 dir, last_block));
}

TEST(JitterCli, MissingFileAndBadArguments) {
  const auto missing = run_command(jitter("/nonexistent/can.log"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("/nonexistent/can.log: no such file"), std::string::npos) << missing.err;

  const std::string dir = fresh_dir("args");
  write_file(dir + "/can.log", synthetic_capture());
  const auto bad_pair = run_command(jitter(dir + "/can.log --pair LBL_Range"));
  EXPECT_EQ(bad_pair.exit_code, 2);
  EXPECT_NE(bad_pair.err.find("REQUEST:REPLY"), std::string::npos) << bad_pair.err;
  const auto name_without_dbc = run_command(jitter(dir + "/can.log --pair OBC_LblPingReq:LBL_Range"));
  EXPECT_EQ(name_without_dbc.exit_code, 2);
  EXPECT_NE(name_without_dbc.err.find("no --dbc"), std::string::npos) << name_without_dbc.err;
  const auto bad_dbc = run_command(jitter(dir + "/can.log --dbc /nonexistent.dbc"));
  EXPECT_EQ(bad_dbc.exit_code, 2);
  EXPECT_NE(bad_dbc.err.find("--dbc"), std::string::npos) << bad_dbc.err;
}

TEST(JitterCli, PngPlotsPerMessage) {
  if (bridge::analysis::find_gnuplot().empty()) GTEST_SKIP() << "gnuplot not installed";
  const std::string dir = fresh_dir("png");
  write_file(dir + "/can.log", synthetic_capture());
  const auto r = run_command(jitter(fmt::format("{0}/can.log --dbc {1} --png {0}/plots", dir, source_path("can-defs/lauv.dbc"))));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote 8 plots"), std::string::npos) << r.out;  // 4 messages x (histogram, period)
  for (const char* name : {"vcan0_020_AHRS_Euler_histogram.png", "vcan0_020_AHRS_Euler_period.png", "vcan0_7AB_period.png"}) {
    const std::string path = dir + "/plots/" + name;
    std::ifstream png(path, std::ios::binary);
    ASSERT_TRUE(png) << path;
    char magic[8] = {};
    png.read(magic, 8);
    EXPECT_EQ(std::string(magic, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << path;
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/plots/plots.gp"));
}

TEST(JitterCli, PngWithoutGnuplotIsAClearError) {
  const std::string dir = fresh_dir("nognuplot");
  write_file(dir + "/can.log", synthetic_capture());
  const auto r = run_command(fmt::format("PATH=/nonexistent {} {}/can.log --png {}/plots", jitter(""), dir, dir));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("needs gnuplot"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lauv::test
