#include "bridge_run.h"

#include <signal.h>

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "bridge_facts.h"
#include "test_files.h"

namespace lauv::test {

std::vector<std::string> serial_run_argv(const std::string& dir, const std::vector<std::string>& devices,
                                         const std::vector<std::string>& sets, const std::string& config) {
  std::vector<std::string> argv = {binary_path("lauv-hil"), "run", "--config", config, "--log-dir",
                                   dir + "/run", "--quiet", "--set", "devices_on=serial", "--set", "serial.tty_dir=" + dir + "/tty"};
  for (const char* d : kSerialDevices)
    if (std::find(devices.begin(), devices.end(), d) == devices.end()) {
      argv.push_back("--set");
      argv.push_back(fmt::format("serial.devices.{}.enabled=false", d));
    }
  for (const auto& s : sets) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  return argv;
}

namespace {

// config/lauv.yaml with the vehicle's initial position at depth_m, written into dir.
std::string config_at_depth(const std::string& dir, double depth_m) {
  std::string text = read_file(source_path("config/lauv.yaml"));
  const std::string afloat = "position_ned_m: [0.0, 0.0, 0.0716]";
  const auto at = text.find(afloat);
  if (at == std::string::npos) throw std::runtime_error("config/lauv.yaml: no '" + afloat + "' to replace");
  text.replace(at, afloat.size(), fmt::format("position_ned_m: [0.0, 0.0, {}]", depth_m));
  const std::string config = dir + "/lauv.yaml";
  write_file(config, text);
  return config;
}

}  // namespace

BridgeRun::BridgeRun(const std::string& folder, const SerialRunOptions& options) : dir_(fresh_test_dir(folder)) {
  const std::string config = options.initial_depth_m ? config_at_depth(dir_, *options.initial_depth_m) : source_path("config/lauv.yaml");
  std::vector<std::string> argv = serial_run_argv(dir_, options.devices, options.sets, config);
  // The copy is read from another folder: the DBC by its path in the source tree.
  if (options.initial_depth_m) argv.insert(argv.end(), {"--set", "can.dbc=" + source_path("can-defs/lauv.dbc")});
  argv.push_back("--realtime");
  if (!options.scenario_yaml.empty()) {
    write_file(dir_ + "/scenario.yaml", options.scenario_yaml);
    argv.push_back("--scenario");
    argv.push_back(dir_ + "/scenario.yaml");
  }
  bridge_ = std::make_unique<ChildProcess>(argv, dir_ + "/bridge.out");
}

BridgeRunOptions serial_on(std::vector<std::string> sets) {
  BridgeRunOptions o;
  o.can_interface = "";
  o.sets = {"devices_on=serial"};
  o.sets.insert(o.sets.end(), sets.begin(), sets.end());
  return o;
}

BridgeRun::BridgeRun(const std::string& folder, const BridgeRunOptions& options) : dir_(fresh_test_dir(folder)) { start(options); }

BridgeRun::BridgeRun(const ExistingFolder& folder, const BridgeRunOptions& options) : dir_(folder.path) { start(options); }

void BridgeRun::start(const BridgeRunOptions& o) {
  std::vector<std::string> argv{binary_path("lauv-hil")};
  argv.insert(argv.end(), o.command.begin(), o.command.end());
  if (!o.world.empty()) {
    argv.insert(argv.end(), {"--world", o.world});
  } else {
    argv.insert(argv.end(), {"--config", o.config});
    if (!o.can_interface.empty()) argv.insert(argv.end(), {"--can", o.can_interface});
  }
  argv.insert(argv.end(), {"--log-dir", run_dir()});
  if (o.quiet) argv.push_back("--quiet");
  for (const auto& s : o.scenarios) argv.insert(argv.end(), {"--scenario", s});
  for (std::size_t i = 0; i < o.scenario_yamls.size(); ++i) {
    const std::string file = fmt::format("{}/scenario-{}.yaml", dir_, i + 1);
    write_file(file, o.scenario_yamls[i]);
    argv.insert(argv.end(), {"--scenario", file});
  }
  for (const auto& s : o.sets) argv.insert(argv.end(), {"--set", s});
  argv.insert(argv.end(), o.extra.begin(), o.extra.end());
  bridge_ = std::make_unique<ChildProcess>(argv, dir_ + "/bridge.out");
}

std::string BridgeRun::run_file(const std::string& file) const { return read_file(run_path(file)); }

std::string BridgeRun::output() const { return read_file(dir_ + "/bridge.out"); }

void BridgeRun::wait_past_boot(double boot_s) const {
  ASSERT_TRUE(wait_for_sim_time(run_dir(), boot_s + 0.05)) << "the bridge never reached t = " << boot_s << " s\n" << output();
}

int BridgeRun::stop() { return bridge_->stop(SIGTERM); }

int BridgeRun::wait(double timeout_s) { return bridge_->wait(timeout_s); }

nlohmann::json BridgeRun::stop_and_summary() {
  EXPECT_EQ(stop(), 0) << output();
  return nlohmann::json::parse(run_file("summary.json"));  // (throws, failing the test, when missing)
}

TruthLog BridgeRun::stop_and_read_truth() {
  EXPECT_EQ(stop(), 0) << output();
  return TruthLog::load(run_path("truth.csv"));
}

}  // namespace lauv::test
