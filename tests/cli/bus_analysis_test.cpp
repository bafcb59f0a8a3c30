// `lauv-hil bus-analysis` as a user runs it: the shipped DBC's response-time bounds, an
// overloaded bus, and the errors for a DBC it cannot use.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "run_command.h"
#include "test_files.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

TEST(BusAnalysis, TheShippedBusMeetsEveryPeriodWithItsBounds) {
  const auto r = run_command(fmt::format("{} bus-analysis --json", binary_path("lauv-hil")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["bitrate_bit_s"], 500000);  // the DBC's BS_
  EXPECT_TRUE(j["schedulable"].get<bool>());
  ASSERT_EQ(j["messages"].size(), 17u);  // every message with a GenMsgCycleTime
  // The highest priority: blocked by one 135-bit frame, its own 135 bits, its 0.4 ms jitter.
  const auto& first = j["messages"][0];
  EXPECT_EQ(first["name"], "OBC_ThrusterCmd");
  EXPECT_NEAR(first["frame_time_s"].get<double>(), 135 / 500000.0, 1e-12);
  EXPECT_NEAR(first["response_s"].get<double>(), 2 * 135 / 500000.0 + 0.0004, 1e-12);
  // 17 frames of 270 us at 20 ms to 1 s: 6.4 % of the bus.
  EXPECT_NEAR(j["utilisation"].get<double>(), 0.0642, 0.0005);
  const auto table = run_command(fmt::format("{} bus-analysis --jitter-ms 0", binary_path("lauv-hil")));
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("AHRS_Euler              0x020    0.270    0.270"), std::string::npos) << table.out;
}

TEST(BusAnalysis, AnOverloadedBusSaysWhichMessagesMissAndExitsOne) {
  const auto r = run_command(fmt::format("{} bus-analysis --bitrate 20000", binary_path("lauv-hil")));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("AHRS_Euler"), std::string::npos);
  EXPECT_NE(r.out.find("misses its period"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the bus is full at this priority"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(run_command(fmt::format("{} bus-analysis --bitrate 20000 --json", binary_path("lauv-hil"))).out);
  EXPECT_FALSE(j["schedulable"].get<bool>());
  EXPECT_NEAR(j["messages"][0]["response_s"].get<double>(), 2 * 135 / 20000.0 + 0.0004, 1e-12);  // the top still gets through
  EXPECT_FALSE(j["messages"][2]["schedulable"].get<bool>());  // AHRS_Euler: 27.4 ms, its period is 20 ms
  EXPECT_TRUE(j["messages"][2]["response_s"].is_number());
  EXPECT_TRUE(j["messages"][5]["response_s"].is_null());      // AHRS_MagField: the bus is full at its level
}

TEST(BusAnalysis, ADbcItCannotUseIsABadArgument) {
  const auto missing = run_command(fmt::format("{} bus-analysis --dbc /no/such.dbc", binary_path("lauv-hil")));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--dbc: /no/such.dbc"), std::string::npos) << missing.err;
  const std::string dir = fresh_test_dir("lauv-bus-analysis");
  write_file(dir + "/none.dbc", "VERSION \"\"\nBS_: 500000\nBU_: A\nBO_ 16 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|255] \"\" A\n");
  const auto none = run_command(fmt::format("{} bus-analysis --dbc {}/none.dbc", binary_path("lauv-hil"), dir));
  EXPECT_EQ(none.exit_code, 2) << none.err;
  EXPECT_NE(none.err.find("has no periodic message"), std::string::npos) << none.err;
  const auto bad_rate = run_command(fmt::format("{} bus-analysis --bitrate 0", binary_path("lauv-hil")));
  EXPECT_EQ(bad_rate.exit_code, 2) << bad_rate.err;
}

TEST(BusAnalysis, AFifoNodeTheDbcDoesNotHaveIsAConfigErrorAtItsLine) {
  const std::string dir = fresh_test_dir("lauv-fifo-nodes");
  write_file(dir + "/fifo.yaml", fmt::format("extends: {}\ncan:\n  fifo_nodes: \"SCU, XX\"\n", source_path("config/lauv.yaml")));
  const auto r = run_command(fmt::format("{} config --check {}/fifo.yaml", binary_path("lauv-hil"), dir));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("fifo.yaml:3: 'can.fifo_nodes': no node 'XX' transmits in "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(its nodes: AHRS, DEPTH, GPS, LBL, MCU, OBC, SCU)"), std::string::npos) << r.err;
  write_file(dir + "/ok.yaml", fmt::format("extends: {}\ncan:\n  fifo_nodes: \"SCU, MCU\"\n  bus_timing: classic\n",
                                           source_path("config/lauv.yaml")));
  const auto ok = run_command(fmt::format("{} config --check {}/ok.yaml", binary_path("lauv-hil"), dir));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

}  // namespace
}  // namespace lauv::test
