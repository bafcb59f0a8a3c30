// `lauv-hil run` as a child process with its serial twins on ptys, for the end-to-end tests
// that play the on-board drivers: devices_on: serial and only the given devices enabled, the
// ttys in FOLDER/tty, the run's logs in FOLDER/run, the daemon's output in FOLDER/bridge.out.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "child_process.h"
#include "test_paths.h"
#include "truth_log.h"

namespace lauv::test {

// The serial devices of the shipped config (config/lauv.yaml), by their config names.
inline const char* const kSerialDevices[] = {"broom", "scrtv4", "keller", "ahrs", "umodem", "gps"};

// `lauv-hil run --config CONFIG --log-dir DIR/run --quiet` with devices_on: serial, the ttys in
// DIR/tty, every serial device but `devices` disabled, then `--set S` for each of sets.
std::vector<std::string> serial_run_argv(const std::string& dir, const std::vector<std::string>& devices,
                                         const std::vector<std::string>& sets = {},
                                         const std::string& config = source_path("config/lauv.yaml"));

struct SerialRunOptions {
  std::vector<std::string> devices = {};  // the serial devices enabled
  std::vector<std::string> sets = {};     // --set KEY=VALUE
  std::string scenario_yaml = {};         // written to FOLDER/scenario.yaml and passed as --scenario ("": none)
  // The shipped config with the vehicle starting at this depth (--set takes no vectors, so a
  // copy of config/lauv.yaml is written to FOLDER/lauv.yaml).
  std::optional<double> initial_depth_m = {};
};

// One `lauv-hil run --realtime` in TempDir()/folder (emptied first).
class BridgeRun {
 public:
  BridgeRun(const std::string& folder, const SerialRunOptions& options);
  std::string tty(const std::string& device) const { return dir_ + "/tty/" + device; }
  std::string run_dir() const { return dir_ + "/run"; }
  std::string run_path(const std::string& file) const { return dir_ + "/run/" + file; }
  std::string run_file(const std::string& file) const;  // its text ("" when missing)
  std::string output() const;                           // what the daemon printed
  // The fact a driver waits for instead of sleeping through the device's boot: the daemon's
  // virtual time is past it (the twins boot in virtual time; a loaded host takes longer).
  void wait_past_boot(double boot_s) const;
  // Stops the daemon (SIGTERM); its exit status.
  int stop();
  // Stops it, expects exit status 0 and reads its truth.csv.
  TruthLog stop_and_read_truth();
  bool running() { return bridge_->running(); }

 private:
  std::string dir_;
  std::unique_ptr<ChildProcess> bridge_;
};

}  // namespace lauv::test
