#include "analysis/capture.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "analysis/pcap_capture.h"
#include "candump.h"

namespace lauv::bridge::analysis {
std::uint16_t capture_interface_index(Capture& capture, std::string_view name) {
  // Captures have a handful of interfaces: a linear search beats hashing.
  for (std::size_t i = 0; i < capture.interfaces.size(); ++i) {
    if (capture.interfaces[i] == name) return static_cast<std::uint16_t>(i);
  }
  if (capture.interfaces.size() >= 0xFFFF) throw CaptureError(fmt::format("{}: more than 65535 interfaces", capture.source));
  capture.interfaces.emplace_back(name);
  return static_cast<std::uint16_t>(capture.interfaces.size() - 1);
}

Capture parse_capture(std::string_view text, const std::string& source_name, const CaptureReadOptions& options) {
  Capture capture;
  capture.source = source_name;
  capture.frames.reserve(text.size() / 32);  // candump -l lines are ~30-45 bytes
  can::CandumpLine parsed;
  std::string error;
  std::uint64_t line_number = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const void* newline = std::memchr(text.data() + pos, '\n', text.size() - pos);
    const std::size_t end = newline ? static_cast<std::size_t>(static_cast<const char*>(newline) - text.data()) : text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (line.size() > can::kMaxCandumpLineBytes)
      throw CaptureError(fmt::format("{}:{}: line longer than {} bytes: not a candump -l log", source_name, line_number,
                                     can::kMaxCandumpLineBytes));
    const can::CandumpLineKind kind = can::parse_candump_line(line, parsed, error);
    if (kind == can::CandumpLineKind::kBlank) continue;
    if (kind == can::CandumpLineKind::kErrorFrame) {  // the controller's state, no message: as for pcap
      ++capture.other_packets;
      continue;
    }
    std::int64_t time_ns = 0;
    if (kind == can::CandumpLineKind::kFrame && !can::parse_candump_stamp_ns(parsed.timestamp, time_ns)) {
      error = fmt::format("the timestamp is out of range (0 to {} s, at most 9 digits of fraction)", kMaxTimestampSeconds);
    } else if (kind == can::CandumpLineKind::kFrame) {
      CaptureFrame frame;
      frame.time_ns = time_ns;
      frame.id = parsed.frame.id;
      frame.extended = parsed.frame.extended;
      frame.remote = parsed.frame.remote;
      frame.data_length = parsed.frame.remote ? 0 : parsed.frame.len;
      frame.interface_index = capture_interface_index(capture, parsed.iface);
      capture.frames.push_back(frame);
      if (options.keep_payloads) capture.payloads.push_back(parsed.frame.data);
      continue;
    }
    const std::string message = fmt::format("{}:{}: {}", source_name, line_number, error);
    if (!options.skip_bad_lines) throw CaptureError(message + " (--skip-bad counts and skips such lines)");
    ++capture.bad_lines;
    if (capture.bad_line_examples.size() < options.bad_line_examples) capture.bad_line_examples.push_back(message);
  }
  capture.lines = line_number;
  return capture;
}

Capture read_capture_file(const std::string& path, const CaptureReadOptions& options) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw CaptureError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  std::string text;
  char buffer[1 << 16];
  std::size_t n = 0;
  std::uint64_t newlines = 0;
  std::size_t line_bytes = 0;  // of the line still open at the end of the text
  std::optional<CaptureFormat> format;  // from the first 4 bytes
  // The line bound is checked while reading: /dev/zero or a binary file is refused at its
  // first long line instead of filling the memory.
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) {
    const std::size_t scanned_before = text.size();
    text.append(buffer, n);
    if (!format && text.size() >= 4) format = capture_format_of(text);
    if (format && *format != CaptureFormat::kCandump) continue;
    for (std::size_t i = scanned_before; i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++newlines;
        line_bytes = 0;
      } else if (++line_bytes > can::kMaxCandumpLineBytes) {
        throw CaptureError(fmt::format("{}:{}: line longer than {} bytes: not a candump -l log", path, newlines + 1,
                                       can::kMaxCandumpLineBytes));
      }
    }
  }
  if (std::ferror(file.get())) throw CaptureError(fmt::format("{}: read error: {}", path, std::strerror(errno)));
  if (format && *format != CaptureFormat::kCandump) return parse_pcap_capture(text, path, options);
  return parse_capture(text, path, options);
}

}  // namespace lauv::bridge::analysis
