// `lauv-hil replay` refuses what it cannot replay before it touches a bus: unknown nodes (the
// DBC's listed), OBC, a log without the nodes' frames, malformed lines (file:line; --skip-bad
// as in `lauv-hil jitter`), --fast; each with its exit status (2 arguments, 1 the file).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "run_command.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

std::string test_dir() {
  const std::string dir = (std::filesystem::path(::testing::TempDir()) /
                           ("lauv-replay-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name())))
                              .lexically_normal()
                              .string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string write_log(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/can.log";
  std::ofstream(path) << text;
  return path;
}

const char* const kLog =
    "(1700000000.000000) vcan0 020#0102030405060708 T\n"
    "(1700000000.010000) vcan0 030#11223344556677AA T\n"
    "(1700000000.020000) vcan0 010#0000000000000001 R\n";

// The interface does not exist on this host (or in UML without it): a replay that got past
// every check fails to open it (exit 5); the checks come first.
std::string replay(const std::string& dir, const std::string& args) {
  return binary_path("lauv-hil") + " replay " + args + " --config " + source_path("config/lauv.yaml") +
         " --can lauvnone0 --control none --quiet --log-dir " + dir + "/run";
}

TEST(ReplayInputs, UnknownNodeListsTheDbcsTransmitters) {
  const std::string dir = test_dir();
  const auto r = run_command(replay(dir, write_log(dir, kLog) + " --nodes MCU,ESC"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("'ESC' transmits nothing in"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("OBC, AHRS, MCU, SCU, DEPTH, LBL, GPS"), std::string::npos) << r.err;
}

TEST(ReplayInputs, ObcIsRefused) {
  const std::string dir = test_dir();
  const auto r = run_command(replay(dir, write_log(dir, kLog) + " --nodes OBC"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("OBC is the on-board software's own node"), std::string::npos) << r.err;
}

TEST(ReplayInputs, ALogWithoutTheNodesFramesIsRefused) {
  const std::string dir = test_dir();
  const std::string log = write_log(dir, kLog);
  const auto r = run_command(replay(dir, log + " --nodes DEPTH"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(log + ": no frame of DEPTH on vcan0 (3 frames: AHRS 1, MCU 1, OBC 1 of other nodes"), std::string::npos)
      << r.err;
}

TEST(ReplayInputs, AMalformedLineNamesFileAndLineAndSkipBadCountsIt) {
  const std::string dir = test_dir();
  const std::string log = write_log(dir, std::string(kLog) + "(1700000000.030000) vcan0 030#1G T\n");
  const auto r = run_command(replay(dir, log + " --nodes MCU"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(log + ":4:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--skip-bad"), std::string::npos) << r.err;
  // With --skip-bad the line is counted and named, and the replay goes on to open the bus (absent: 5).
  const auto skipped = run_command(replay(dir, log + " --nodes MCU --skip-bad"));
  EXPECT_EQ(skipped.exit_code, 5) << skipped.err;
  EXPECT_NE(skipped.err.find("skipped " + log + ":4:"), std::string::npos) << skipped.err;
}

TEST(ReplayInputs, FastModeIsRefusedWithTheReason) {
  const std::string dir = test_dir();
  const auto r = run_command(replay(dir, write_log(dir, kLog) + " --nodes MCU --fast"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("replay runs in real time only"), std::string::npos) << r.err;
}

TEST(ReplayInputs, NodesAreRequiredAndAMissingLogIsNamed) {
  const std::string dir = test_dir();
  EXPECT_EQ(run_command(replay(dir, write_log(dir, kLog))).exit_code, 2);
  const auto r = run_command(replay(dir, dir + "/none.log --nodes MCU"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(dir + "/none.log: cannot open"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lauv::test
