// Cuts a byte stream into lines of at most a given length. A longer line is reported
// once, as soon as it passes the limit, and the rest of it (up to its '\n') is skipped,
// so a client that sends too much keeps its connection and never costs more memory
// than the limit.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace lauv::bridge {

struct FramedLine {
  std::string text;      // without '\n' and a '\r' before it; empty when overlong
  bool overlong = false;
};

class LineFramer {
 public:
  explicit LineFramer(std::size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {}

  // Complete lines found in these bytes (and the ones before them), in order.
  std::vector<FramedLine> feed(std::string_view bytes);
  // Bytes of the unfinished line held so far.
  std::size_t pending_bytes() const { return partial_.size(); }

 private:
  void append_to_line(std::string_view piece, std::vector<FramedLine>& lines);

  std::size_t max_line_bytes_;
  std::string partial_;
  bool skipping_overlong_ = false;
};

}  // namespace lauv::bridge
