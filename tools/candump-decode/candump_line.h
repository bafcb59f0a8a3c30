// One line of a `candump -l` log: "(1702450000.123456) vcan0 123#DEADBEEF", "123#R" for a
// remote frame, 8 hex digits for an extended ID; then, optionally, candump -x's direction
// flag ("... 123#DEADBEEF T": T sent by the logging host, R received), as lauv-hil's can.log
// writes it; anything after that is a comment.
#pragma once

#include <string>
#include <string_view>

#include "can_frame.h"

namespace lauv::tools {

struct LogLine {
  std::string_view timestamp;   // between the parentheses, as written: "1702450000.123456"
  std::string_view iface;       // "vcan0"
  std::string_view frame_text;  // "123#DEADBEEF", as written
  can::CanFrame frame;
  char direction = 0;  // 'T' or 'R' from the flag after the frame; 0 without one
};

enum class LineKind {
  kFrame,
  kBlank,      // empty, or a '#' comment
  kMalformed,  // error says why
  kErrorFrame,  // candump -e's error frame (CAN_ERR_FLAG): frame.id holds the error classes, no message
};

// The views in `out` point into `line`. No allocation unless the line is malformed.
LineKind parse_candump_line(std::string_view line, LogLine& out, std::string& error);

}  // namespace lauv::tools
