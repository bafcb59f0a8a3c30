#include "candump_line.h"

#include <algorithm>
#include <charconv>

namespace lauv::tools {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::size_t skip_blanks(std::string_view s, std::size_t pos) {
  while (pos < s.size() && is_blank(s[pos])) ++pos;
  return pos;
}

std::size_t word_end(std::string_view s, std::size_t pos) {
  while (pos < s.size() && !is_blank(s[pos])) ++pos;
  return pos;
}

// seconds[.fraction]
bool valid_timestamp(std::string_view t) {
  const std::size_t dot = t.find('.');
  const std::string_view seconds = t.substr(0, dot);
  const std::string_view fraction = dot == std::string_view::npos ? std::string_view{} : t.substr(dot + 1);
  auto all_digits = [](std::string_view s) {
    for (char c : s) {
      if (!is_digit(c)) return false;
    }
    return true;
  };
  return !seconds.empty() && all_digits(seconds) && all_digits(fraction) && (dot == std::string_view::npos || !fraction.empty());
}

// "123#DEADBEEF", "1ABCDEF0#11.22", "123#R", "123#R4"
bool parse_frame(std::string_view text, can::CanFrame& frame, bool& error_frame, std::string& error) {
  error_frame = false;
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos) {
    error = "expected ID#DATA";
    return false;
  }
  const std::string_view id_hex = text.substr(0, hash);
  if (id_hex.size() != 3 && id_hex.size() != 8) {
    error = "the ID must have 3 (standard) or 8 (extended) hex digits";
    return false;
  }
  std::uint32_t id = 0;
  const auto [id_end, ec] = std::from_chars(id_hex.data(), id_hex.data() + id_hex.size(), id, 16);
  if (ec != std::errc() || id_end != id_hex.data() + id_hex.size()) {
    error = "the ID is not hexadecimal";
    return false;
  }
  frame = can::CanFrame{};
  frame.extended = id_hex.size() == 8;
  // candump -e: an error frame is CAN_ERR_FLAG with the error classes (linux/can/error.h).
  constexpr std::uint32_t kCanErrorFlag = 0x20000000u;
  error_frame = frame.extended && (id & 0xE0000000u) == kCanErrorFlag;
  if (error_frame) id &= 0x1FFFFFFFu;
  if ((frame.extended && id > 0x1FFFFFFFu) || (!frame.extended && id > 0x7FFu)) {
    error = frame.extended ? "extended ID beyond 29 bits" : "standard ID beyond 0x7FF";
    return false;
  }
  frame.id = id;

  std::string_view data = text.substr(hash + 1);
  if (!data.empty() && data.front() == '#') {
    error = "CAN FD frames are not supported";
    return false;
  }
  if (!data.empty() && data.front() == 'R') {
    frame.remote = true;
    if (data.size() == 2 && data[1] >= '0' && data[1] <= '8') {
      frame.len = static_cast<std::uint8_t>(data[1] - '0');
    } else if (data.size() != 1) {
      error = "expected R or R<len 0..8> for a remote frame";
      return false;
    }
    return true;
  }
  std::size_t len = 0;
  for (std::size_t i = 0; i < data.size();) {
    if (data[i] == '.') {  // cansend's optional byte separator
      ++i;
      continue;
    }
    const int high = hex_value(data[i]);
    const int low = i + 1 < data.size() ? hex_value(data[i + 1]) : -1;
    if (high < 0 || low < 0) {
      error = "the data must be pairs of hex digits";
      return false;
    }
    if (len == frame.data.size()) {
      error = "more than 8 data bytes";
      return false;
    }
    frame.data[len++] = static_cast<std::uint8_t>(high << 4 | low);
    i += 2;
  }
  frame.len = static_cast<std::uint8_t>(len);
  return true;
}

}  // namespace

LineKind parse_candump_line(std::string_view line, LogLine& out, std::string& error) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  std::size_t pos = skip_blanks(line, 0);
  if (pos == line.size() || line[pos] == '#') return LineKind::kBlank;

  if (line[pos] != '(') {
    error = "expected '(' and the timestamp";
    return LineKind::kMalformed;
  }
  const std::size_t close = line.find(')', pos);
  if (close == std::string_view::npos) {
    error = "expected ')' after the timestamp";
    return LineKind::kMalformed;
  }
  out.timestamp = line.substr(pos + 1, close - pos - 1);
  if (!valid_timestamp(out.timestamp)) {
    error = "the timestamp must be seconds[.fraction]";
    return LineKind::kMalformed;
  }

  pos = skip_blanks(line, close + 1);
  std::size_t end = word_end(line, pos);
  if (pos == close + 1 || end == pos) {
    error = "expected the interface after the timestamp";
    return LineKind::kMalformed;
  }
  out.iface = line.substr(pos, end - pos);
  // A Linux interface name (IFNAMSIZ - 1 bytes); printable ASCII so that every report and
  // JSON line that quotes it stays valid text.
  const bool printable = std::all_of(out.iface.begin(), out.iface.end(), [](char c) { return c > 0x20 && c < 0x7F; });
  if (out.iface.size() > 15 || !printable) {
    error = "the interface must be a Linux interface name (1 to 15 printable ASCII characters)";
    return LineKind::kMalformed;
  }

  pos = skip_blanks(line, end);
  end = word_end(line, pos);
  if (end == pos) {
    error = "expected the frame (ID#DATA) after the interface";
    return LineKind::kMalformed;
  }
  out.frame_text = line.substr(pos, end - pos);
  // candump -x's direction flag, if the next word is one; whatever follows is a comment.
  pos = skip_blanks(line, end);
  const std::string_view flag = line.substr(pos, word_end(line, pos) - pos);
  out.direction = flag == "T" || flag == "R" ? flag.front() : '\0';
  bool error_frame = false;
  if (!parse_frame(out.frame_text, out.frame, error_frame, error)) return LineKind::kMalformed;
  return error_frame ? LineKind::kErrorFrame : LineKind::kFrame;
}

}  // namespace lauv::tools
