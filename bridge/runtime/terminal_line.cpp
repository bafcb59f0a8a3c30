#include "runtime/terminal_line.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <charconv>
#include <cstdlib>
#include <cstring>

namespace lauv::bridge {

TerminalStyle stderr_style() {
  TerminalStyle style;
  const char* term = std::getenv("TERM");
  style.in_place = ::isatty(STDERR_FILENO) != 0 && term != nullptr && *term != '\0' && std::strcmp(term, "dumb") != 0;
  winsize size{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) {
    style.columns = size.ws_col;
  } else if (const char* columns = std::getenv("COLUMNS"); columns != nullptr) {
    std::size_t n = 0;
    const char* end = columns + std::strlen(columns);
    if (const auto [ptr, ec] = std::from_chars(columns, end, n); ec == std::errc() && ptr == end && n > 0) style.columns = n;
  }
  return style;
}

std::string fit_to_width(std::string_view line, std::size_t columns) {
  const std::size_t room = columns > 1 ? columns - 1 : 1;  // the last column would wrap the cursor
  std::size_t width = 0, cut = 0;
  for (std::size_t i = 0; i < line.size();) {
    // One character: a lead byte and its continuation bytes (10xxxxxx).
    std::size_t next = i + 1;
    while (next < line.size() && (static_cast<unsigned char>(line[next]) & 0xC0u) == 0x80u) ++next;
    if (width == room) return std::string(line.substr(0, cut)) + "\u2026";  // one more would not fit
    ++width;
    if (width < room) cut = next;  // keep a column for the ellipsis if the line goes on
    i = next;
  }
  return std::string(line);  // it fits
}

const char* clear_status_prefix(const TerminalStyle& style) { return style.in_place ? "\r\033[K" : ""; }

}  // namespace lauv::bridge
