// A candump `-l` capture in memory: every frame's time (integer nanoseconds, exactly as
// written: candump prints microseconds), interface, ID and length, in log order.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "candump.h"

namespace lauv::bridge::analysis {

struct CaptureFrame {
  std::int64_t time_ns = 0;  // since the epoch, as in the log
  std::uint32_t id = 0;      // 11 or 29 bits
  std::uint16_t interface_index = 0;  // into Capture::interfaces
  std::uint8_t data_length = 0;       // bytes on the wire (0 for a remote frame)
  bool extended = false;
  bool remote = false;
};

struct Capture {
  std::string source;                  // file name (for messages)
  std::string format = "candump";      // "candump", "pcap", "pcapng" (pcap_capture.h)
  std::vector<std::string> interfaces;  // in order of first appearance
  std::vector<CaptureFrame> frames;     // log order (not necessarily time order)
  // The data bytes of frames[i] (zero-padded), only when read with keep_payloads (replay):
  // the timing analysis needs none and a large capture stays smaller without them.
  std::vector<std::array<std::uint8_t, 8>> payloads;
  std::uint64_t lines = 0;              // every line read, blank ones included (pcap: every packet)
  std::uint64_t other_packets = 0;      // error frames (candump -e, pcap), pcap packets of interfaces that are not CAN
  std::uint64_t bad_lines = 0;          // malformed lines skipped (only with skip_bad_lines)
  std::vector<std::string> bad_line_examples;  // "file:line: why", the first few
};

// The latest timestamp a capture may hold (nanoseconds since the epoch in an int64, year 2262):
// what the candump reader takes, and the bound for pcap too.
inline constexpr std::int64_t kMaxTimestampSeconds = can::kMaxCandumpStampSeconds;

// A malformed line, or a file that cannot be read: the message names file:line.
class CaptureError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CaptureReadOptions {
  bool skip_bad_lines = false;  // count and skip malformed lines instead of failing
  std::size_t bad_line_examples = 5;
  bool keep_payloads = false;  // fill Capture::payloads
};

// The index of the interface called name in capture.interfaces (added when new).
std::uint16_t capture_interface_index(Capture& capture, std::string_view name);

// Parses the text of a candump -l log (can-defs/candump.h). Blank lines and '#' comment lines
// are skipped; a line longer than can::kMaxCandumpLineBytes is an error (even with skip_bad_lines).
Capture parse_capture(std::string_view text, const std::string& source_name, const CaptureReadOptions& options = {});
// Reads and parses a file: a candump -l log, or a pcap/pcapng capture of SocketCAN frames (by
// its first bytes: pcap_capture.h); a missing or unreadable file is a CaptureError naming it.
Capture read_capture_file(const std::string& path, const CaptureReadOptions& options = {});

}  // namespace lauv::bridge::analysis
