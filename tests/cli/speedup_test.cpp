// `lauv-hil run --speedup F` as a user runs it (serial twins on ptys: no CAN needed): virtual
// time paced at F x the wall clock, every wall stamp consistent with it, refused where a real
// UART could not keep up, and its bad values refused like any other option.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "child_process.h"
#include "run_command.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::test {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) { return lauv::test::fresh_test_dir("lauv-speedup-" + name); }

std::string run_line(const std::string& dir, const std::string& extra) {
  return fmt::format("'{}' run --config '{}' --set devices_on=serial --set serial.tty_dir={}/tty --log-dir {}/run --quiet "
                     "--control none {}",
                     binary_path("lauv-hil"), source_path("config/lauv.yaml"), dir, dir, extra);
}

TEST(Speedup, TenTimesTheVehiclesPaceStampsEveryStepATenthOfItsStepApartOnTheWall) {
  const std::string dir = fresh_dir("ten");
  const CommandResult r = run_command(run_line(dir, "--speedup 10 --duration 20"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // truth.csv: t_sim_s and t_wall_s (the wall instant each virtual time was due).
  std::ifstream truth(dir + "/run/truth.csv");
  std::string row;
  std::getline(truth, row);
  std::vector<std::pair<double, double>> times;
  while (std::getline(truth, row)) {
    std::istringstream cells(row);
    std::string t_sim, t_wall;
    std::getline(cells, t_sim, ',');
    std::getline(cells, t_wall, ',');
    times.emplace_back(std::stod(t_sim), std::stod(t_wall));
  }
  ASSERT_EQ(times.size(), 2000u);  // 20 s of 10 ms steps
  const double sim_span_s = times.back().first - times.front().first;
  const double wall_span_s = times.back().second - times.front().second;
  EXPECT_NEAR(wall_span_s / sim_span_s, 0.1, 0.002) << "wall " << wall_span_s << " s for " << sim_span_s << " s";
  const nlohmann::json summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  EXPECT_EQ(summary["speedup"].get<double>(), 10.0);
  EXPECT_EQ(summary["mode"], "realtime");
}

TEST(Speedup, BadFactorsAndFastModeAreRefusedAsBadArguments) {
  const std::string dir = fresh_dir("bad");
  for (const char* bad : {"--speedup 0", "--speedup 0.05", "--speedup 101", "--speedup nan", "--speedup 2 --fast"}) {
    const CommandResult r = run_command(run_line(dir, std::string(bad) + " --duration 1"));
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--speedup"), std::string::npos) << bad << ": " << r.err;
  }
}

TEST(Speedup, ARealUartCannotCarryItsLineFasterAndIsRefusedNamingIt) {
  const std::string dir = fresh_dir("uart");
  const CommandResult r = run_command(run_line(dir, "--speedup 4 --duration 1 --set serial.devices.keller.link=serial "
                                                    "--set serial.devices.keller.path=/dev/ttyS9"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("serial/keller is a real UART"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/dev/ttyS9"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lauv::test
