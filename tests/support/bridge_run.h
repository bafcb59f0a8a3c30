// The daemon as a child process for the end-to-end tests, the one way they start it: the run's
// logs in FOLDER/run, what it prints in FOLDER/bridge.out, stopped with SIGTERM (killed if the
// test ends first). Serial runs put their twins' ttys in FOLDER/tty with only the given devices
// enabled; CAN runs are on a vcan interface (the tests run inside tools/with-vcan).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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

// `lauv-hil COMMAND... --config CONFIG --can IF --log-dir FOLDER/run [--quiet] [--scenario F]...
// [--set S]... EXTRA...` (a world: --world FILE instead of --config and --can).
struct BridgeRunOptions {
  std::vector<std::string> command = {"run"};  // {"replay", LOG, "--nodes", "MCU"} for a replay
  std::string config = source_path("config/lauv.yaml");
  std::string world = {};               // --world FILE (no --config, no --can)
  std::string can_interface = "vcan0";  // --can ("": the config's)
  std::vector<std::string> scenarios = {};  // --scenario FILE, each
  std::vector<std::string> scenario_yamls = {};  // written to FOLDER/scenario-N.yaml, each a --scenario
  std::vector<std::string> sets = {};       // --set KEY=VALUE
  std::vector<std::string> extra = {};      // anything else (--duration, --pcap, --control none, ...)
  bool quiet = true;
};

// config/lauv.yaml with devices_on: serial (no --can) and these --set: a serial run the test wires itself.
BridgeRunOptions serial_on(std::vector<std::string> sets);

// A folder the test made and filled already (a world file, a FIFO): the run goes there as is.
struct ExistingFolder {
  std::string path;
};

class BridgeRun {
 public:
  // One `lauv-hil run --realtime` with serial twins in TempDir()/folder (emptied first).
  BridgeRun(const std::string& folder, const SerialRunOptions& options);
  // One run on CAN (or a world) in TempDir()/folder (emptied first), or in a folder made already.
  BridgeRun(const std::string& folder, const BridgeRunOptions& options);
  BridgeRun(const ExistingFolder& folder, const BridgeRunOptions& options);
  const std::string& dir() const { return dir_; }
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
  // Waits for it to end by itself (--duration); its exit status, -1 on timeout (then killed).
  int wait(double timeout_s);
  // Stops it, expects exit status 0 and reads its summary.json.
  nlohmann::json stop_and_summary();
  std::string control_socket() const { return run_path("control.sock"); }
  // Stops it, expects exit status 0 and reads its truth.csv.
  TruthLog stop_and_read_truth();
  bool running() { return bridge_->running(); }
  pid_t pid() const { return bridge_->pid(); }

 private:
  void start(const BridgeRunOptions& options);

  std::string dir_;
  std::unique_ptr<ChildProcess> bridge_;
};

}  // namespace lauv::test
