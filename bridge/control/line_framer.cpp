#include "line_framer.h"

namespace lauv::bridge {

void LineFramer::append_to_line(std::string_view piece, std::vector<FramedLine>& lines) {
  if (skipping_overlong_ || piece.empty()) return;
  if (partial_.size() + piece.size() > max_line_bytes_) {
    // A '\r' right at the limit might still be the line's end; one byte of slack for it.
    const bool maybe_crlf_at_limit = partial_.size() + piece.size() == max_line_bytes_ + 1 && piece.back() == '\r';
    if (!maybe_crlf_at_limit) {
      partial_.clear();
      partial_.shrink_to_fit();
      skipping_overlong_ = true;
      lines.push_back({{}, true});
      return;
    }
  }
  partial_.append(piece);
}

std::vector<FramedLine> LineFramer::feed(std::string_view bytes) {
  std::vector<FramedLine> lines;
  while (!bytes.empty()) {
    const auto newline = bytes.find('\n');
    if (newline == std::string_view::npos) {
      append_to_line(bytes, lines);
      break;
    }
    append_to_line(bytes.substr(0, newline), lines);
    bytes.remove_prefix(newline + 1);
    if (skipping_overlong_) {
      skipping_overlong_ = false;
      continue;
    }
    if (!partial_.empty() && partial_.back() == '\r') partial_.pop_back();
    if (partial_.size() > max_line_bytes_) {  // the slack byte was not a '\r'
      lines.push_back({{}, true});
    } else {
      lines.push_back({std::move(partial_), false});
    }
    partial_.clear();
  }
  return lines;
}

}  // namespace lauv::bridge
