// How the status line reaches the person at the terminal: on a terminal that can (stderr a
// TTY, TERM set and not "dumb") it is rewritten in place and cut to the terminal's width, so a
// narrow window keeps one row instead of a trail of wrapped ones; otherwise (a pipe, a file, a
// dumb terminal) every status is a whole plain line without escapes.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace lauv::bridge {

struct TerminalStyle {
  bool in_place = false;     // "\r" + the line + erase to its end
  std::size_t columns = 80;  // the terminal's width (TIOCGWINSZ, else $COLUMNS, else 80)
};

// stderr's style now (the width is read each time: a window can be resized during a run).
TerminalStyle stderr_style();
// The line cut to fit in `columns` without the terminal wrapping it (one column left for the
// cursor), at a character boundary (UTF-8), with "…" (3 bytes, 1 column) where it was cut.
std::string fit_to_width(std::string_view line, std::size_t columns);
// What goes before a message printed over the status line: "\r\033[K" in place, else nothing.
const char* clear_status_prefix(const TerminalStyle& style);

}  // namespace lauv::bridge
