// The stand-in's own record as JSON lines: one object per line with a "type" (startup,
// control, lbl_ping, lbl_range, warning, summary) and t_wall (CLOCK_REALTIME, s), so a test
// can line it up with lauv-hil's truth.csv. Flushed line by line: nothing is lost on a crash.
#pragma once

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

namespace lauv::onboard_serial {

class RunLog {
 public:
  RunLog() = default;
  explicit RunLog(const std::string& path);  // empty: no file
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

  void write(const std::string& type, nlohmann::ordered_json fields);
  void set_echo(bool echo) { echo_ = echo; }  // also print non-control records on stdout

 private:
  std::FILE* file_ = nullptr;
  bool echo_ = false;
};

}  // namespace lauv::onboard_serial
