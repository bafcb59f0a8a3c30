// libFuzzer: candump -l lines (can-defs/candump.h, what lauv-candump-decode and `lauv-hil
// jitter` read), each parsed and reported with lauv.dbc in text and JSON as the decoder prints
// them, and every frame read written back and read again as the same frame.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/capture.h"
#include "candump.h"
#include "dbc.h"
#include "frame_reporter.h"

namespace {

// A frame read, written and read again is the frame read (a remote frame's length is not
// written: candump writes "ID#R").
void check_reads_back(const lauv::can::CanFrame& read) {
  std::string text;
  lauv::can::append_candump_line(1, "vcan0", read, 'T', text);
  lauv::can::CandumpLine again;
  std::string error;
  if (lauv::can::parse_candump_line(text, again, error) != lauv::can::CandumpLineKind::kFrame) std::abort();
  const lauv::can::CanFrame& f = again.frame;
  if (f.id != read.id || f.extended != read.extended || f.remote != read.remote || again.direction != 'T') std::abort();
  if (!read.remote && (f.len != read.len || f.data != read.data)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const lauv::can::Database dbc = lauv::can::Database::load_file(LAUV_SOURCE_DIR "/can-defs/lauv.dbc");
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  lauv::tools::FrameReporter as_text(dbc, lauv::tools::FrameReporter::Format::kText);
  lauv::tools::FrameReporter as_json(dbc, lauv::tools::FrameReporter::Format::kJson);
  fmt::memory_buffer out;
  lauv::can::CandumpLine line;
  std::string error;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    if (lauv::can::parse_candump_line(text.substr(pos, end - pos), line, error) == lauv::can::CandumpLineKind::kFrame) {
      as_text.report(line, out);
      out.clear();
      as_json.report(line, out);
      (void)nlohmann::json::parse(std::string_view(out.data(), out.size()));  // throws (a finding) unless valid JSON
      check_reads_back(line.frame);
    }
    out.clear();
    pos = end + 1;
  }
  // The jitter reader on the same text (its own checks: timestamps, line bound).
  try {
    lauv::bridge::analysis::CaptureReadOptions options;
    options.skip_bad_lines = true;
    (void)lauv::bridge::analysis::parse_capture(text, "fuzz.log", options);
  } catch (const lauv::bridge::analysis::CaptureError&) {
  }
  return 0;
}
