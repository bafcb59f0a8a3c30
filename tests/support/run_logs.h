// A run's logs read back (the run folder's events.jsonl, summary.json, faults.log; truth.csv
// and the serial traffic logs through truth_log.h and serial_traffic_log.h): one reader for
// every end-to-end test, so a format change is met in one place.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pty_driver.h"
#include "serial_traffic_log.h"
#include "truth_log.h"

namespace lauv::test {

// Every line of a JSON-lines file (events.jsonl) parsed; a line that is not JSON (an empty one
// included) is a test failure naming the file and line, and is left out.
std::vector<nlohmann::json> read_json_lines(const std::string& path);
// A JSON file (summary.json, timing.json); not JSON (or missing): a test failure and null.
nlohmann::json read_json(const std::string& path);

// When a fault was active, from events.jsonl's fault_on / fault_off ("detail": "ID:name kind=...").
struct FaultWindow {
  double on_wall_s = 1e300, on_sim_s = 1e300;    // its first fault_on
  double off_wall_s = 1e300, off_sim_s = 1e300;  // its first fault_off
  double last_off_wall_s = 1e300;                // its last fault_off (a repeating fault)
  // t_wall_s inside [on + margin, off - margin].
  bool contains(double t_wall_s, double margin_s) const {
    return t_wall_s >= on_wall_s + margin_s && t_wall_s <= off_wall_s - margin_s;
  }
};
// fault name -> its window.
std::map<std::string, FaultWindow> fault_windows(const std::string& events_path);

// faults.log: what one fault did to one serial device's chunks ("... serial:DEV #HEX DIR
// ACTION fault=ID:name t_sim=...").
struct FaultMark {
  std::string action;  // dropped, delayed, truncated, garbage, garbled, ...
  std::size_t bytes = 0;
};
std::vector<FaultMark> serial_fault_marks(const std::string& faults_log_text, const std::string& device, int id,
                                          const std::string& name);

// summary.json's faults: frames_touched per fault name (empty when the file has none).
std::map<std::string, std::uint64_t> frames_touched(const std::string& summary_path);

// Bytes with a stamp each: what a driver read (CLOCK_REALTIME receive stamps) or what the
// daemon logged (serial-<device>.log's t_sim).
struct StampedStream {
  std::string bytes;
  std::vector<double> t;
  void add(const std::vector<TimedBytes>& chunks);
};
// One direction of a serial traffic log, each byte stamped with its block's t_sim.
StampedStream logged_stream(const std::string& serial_log_path, bool from_device);

}  // namespace lauv::test
