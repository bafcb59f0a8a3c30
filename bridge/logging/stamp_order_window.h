// can.log in time order: the frames the bridge received carry the kernel's receive stamp and
// reach the log when the loop takes them, after frames it sent later (stamped when sent).
// The writer thread holds each line until the newest stamp handed over is `window` past it,
// then writes the held lines oldest first (equal stamps in the order they came).
//
// Guarantee: every line whose stamp is at most `window` older than the newest stamp handed
// over before it is written in stamp order, so the file's stamps never decrease. A line older
// than that (the loop stalled longer than the window, or CLOCK_REALTIME stepped back) is
// written at once, never dropped, and counted in out_of_order().
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace lauv::bridge {

class StampOrderWindow {
 public:
  explicit StampOrderWindow(std::int64_t window_us) : window_us_(window_us) {}

  // Takes one line (with its '\n'); appends to `out` every line that is due.
  void add(std::int64_t stamp_us, std::string_view line, std::string& out);
  // Appends every held line (the end of the log, or a flush to disk that must be whole).
  void release_all(std::string& out);

  std::uint64_t out_of_order() const { return out_of_order_; }
  std::size_t held_lines() const { return held_.size(); }
  std::int64_t window_us() const { return window_us_; }

 private:
  void release_up_to(std::int64_t watermark_us, std::string& out);

  std::int64_t window_us_;
  std::multimap<std::int64_t, std::string> held_;  // multimap: equal keys stay in insertion order
  bool any_added_ = false;
  bool any_written_ = false;
  std::int64_t newest_us_ = 0;
  std::int64_t last_written_us_ = 0;
  std::uint64_t out_of_order_ = 0;
};

}  // namespace lauv::bridge
