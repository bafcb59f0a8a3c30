#include "stamp_order_window.h"

#include <algorithm>
#include <limits>

namespace lauv::bridge {

void StampOrderWindow::add(std::int64_t stamp_us, std::string_view line, std::string& out) {
  if (any_written_ && stamp_us < last_written_us_) {
    out.append(line);  // too late to be put in its place: kept, and counted
    ++out_of_order_;
    return;
  }
  held_.emplace(stamp_us, line);
  newest_us_ = any_added_ ? std::max(newest_us_, stamp_us) : stamp_us;
  any_added_ = true;
  // Saturating: a window wider than the stamps' range holds everything.
  const std::int64_t lowest = std::numeric_limits<std::int64_t>::min();
  release_up_to(newest_us_ < lowest + window_us_ ? lowest : newest_us_ - window_us_, out);
}

void StampOrderWindow::release_all(std::string& out) { release_up_to(std::numeric_limits<std::int64_t>::max(), out); }

void StampOrderWindow::release_up_to(std::int64_t watermark_us, std::string& out) {
  while (!held_.empty() && held_.begin()->first <= watermark_us) {
    const auto first = held_.begin();
    out += first->second;
    last_written_us_ = first->first;
    any_written_ = true;
    held_.erase(first);
  }
}

}  // namespace lauv::bridge
