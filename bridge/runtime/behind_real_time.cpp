#include "runtime/behind_real_time.h"

#include <fmt/format.h>

namespace lauv::bridge {

std::optional<std::string> BehindRealTime::note(double late_s, std::int64_t now_ns) {
  if (late_s < kWarning_s || now_ns < next_warning_ns_) return std::nullopt;
  next_warning_ns_ = now_ns + static_cast<std::int64_t>(kRepeat_s * 1e9);
  ++warnings_;
  return fmt::format(
      "the loop is {:.3f} s behind real time: this machine does not keep up (load, a slow disk, too many vehicles); "
      "the on-board software sees late frames and bytes, so this run's timing is not the vehicle's",
      late_s);
}

}  // namespace lauv::bridge
