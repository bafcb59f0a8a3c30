// A run that cannot keep real time says so beyond the status line: a step this late
// (kWarning_s, 25 steps at 100 Hz) gives a warning and an event, again at most every
// kRepeat_s of wall time while it lasts; the count goes into the summary.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace lauv::bridge {

class BehindRealTime {
 public:
  static constexpr double kWarning_s = 0.25;
  static constexpr double kRepeat_s = 10.0;
  // A step started late_s after its deadline at monotonic now_ns: the warning's text when one is due.
  std::optional<std::string> note(double late_s, std::int64_t now_ns);
  std::uint64_t warnings() const { return warnings_; }

 private:
  std::int64_t next_warning_ns_ = 0;
  std::uint64_t warnings_ = 0;
};

}  // namespace lauv::bridge
