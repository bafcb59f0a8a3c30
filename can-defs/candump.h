// The candump `-l` log line, read and written in one place (as can-utils' lib.c is for its
// tools): lauv-hil's can.log and faults.log, fault scenarios' frames, `lauv-hil jitter` and
// `replay`, lauv-candump-decode and the tests all go through these functions.
//
//   (1702450000.123456) vcan0 123#DEADBEEF        a data frame (3 hex digits: standard ID)
//   (1702450000.123456) vcan0 1ABCDEF0#0102       8 hex digits: an extended ID
//   (1702450000.123456) vcan0 701#R               a remote frame ("701#R4": its length)
//   (1702450000.123456) vcan0 123#DE.AD.BE        cansend's optional byte separators
//   (1702450000.123456) can0 20000004#0004000000000000   candump -e: an error frame (CAN_ERR_FLAG)
//   (1702450000.123456) vcan0 123#DEADBEEF T      candump -x's direction flag, as can.log has it:
//                                                 T sent by the logging host, R received
//
// After the frame (and the flag) anything is a comment; a blank line or one starting with '#'
// holds no frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "can_frame.h"

namespace lauv::can {

// A line under 100 bytes (CAN FD under 300): a longer one means the input is no candump log
// (a binary file, /dev/zero), and reading on would only fill the memory.
inline constexpr std::size_t kMaxCandumpLineBytes = 4096;

// The latest stamp parse_candump_stamp_ns takes: nanoseconds since the epoch in an int64 end
// in 2262.
inline constexpr std::int64_t kMaxCandumpStampSeconds = 9'223'372'035;

// ---- Reading ----

struct CandumpLine {
  std::string_view timestamp;   // between the parentheses, as written: "1702450000.123456"
  std::string_view iface;       // "vcan0"
  std::string_view frame_text;  // "123#DEADBEEF", as written
  CanFrame frame;
  char direction = 0;  // 'T' or 'R' from the flag after the frame; 0 without one
};

enum class CandumpLineKind {
  kFrame,
  kBlank,       // empty, or a '#' comment
  kMalformed,   // error says why
  kErrorFrame,  // candump -e's error frame (CAN_ERR_FLAG): frame.id holds the error classes, no message
};

// The views in `out` point into `line` (a trailing "\n" or "\r\n" is ignored). No allocation
// unless the line is malformed.
CandumpLineKind parse_candump_line(std::string_view line, CandumpLine& out, std::string& error);

// What a frame's text may hold. The defaults are candump's own; a fault scenario's frames are
// stricter in their data and looser in their ID.
struct CandumpFrameSyntax {
  bool any_id_width = false;  // an ID of 1 to 8 hex digits, extended when more than 3 (else exactly 3 or 8)
  bool remote = true;         // "123#R", "123#R4"
  bool byte_dots = true;      // "123#DE.AD"
};

enum class CandumpFrameKind {
  kFrame,
  kErrorFrame,    // CAN_ERR_FLAG in an extended ID: frame.id holds the error classes
  kMalformed,     // not ID#DATA in the syntax: error says why
  kIdOutOfRange,  // well-formed, but the ID is beyond 11 bits (29 when frame.extended)
};

// "123#DEADBEEF" into `frame` (cleared first). The text is checked before the ID's range.
CandumpFrameKind parse_candump_frame(std::string_view text, CanFrame& frame, std::string& error,
                                     const CandumpFrameSyntax& syntax = {});

// "1702450000.123456" -> 1702450000123456000: seconds[.fraction], at most 10 digits of seconds
// (and at most kMaxCandumpStampSeconds) and 9 of fraction; false otherwise.
bool parse_candump_stamp_ns(std::string_view text, std::int64_t& time_ns);

// ---- Writing (upper-case hex, as candump writes it; a remote frame as "ID#R") ----

// A stamp in whole microseconds, rounded as it is printed.
std::int64_t candump_stamp_us(double wall_time_s);
// "(1702450000.123456)", appended to out.
void append_candump_stamp(std::int64_t stamp_us, std::string& out);
// "123#DEADBEEF", appended to out.
void append_candump_frame(const CanFrame& frame, std::string& out);
// "(1702450000.123456) vcan0 123#DEADBEEF", then " T" or " R" for direction 'T' or 'R' (none
// for 0), appended to out without a newline. No fmt call per byte: the loop logs every frame.
void append_candump_line(std::int64_t stamp_us, std::string_view iface, const CanFrame& frame, char direction,
                         std::string& out);

// The same as strings: "(1702450000.123456) vcan0 123#DEADBEEF\n", "(1702450000.123456)",
// "123#DEADBEEF".
std::string candump_line(double wall_time_s, std::string_view iface, const CanFrame& frame);
std::string candump_time(double wall_time_s);
std::string candump_frame_text(const CanFrame& frame);

}  // namespace lauv::can
