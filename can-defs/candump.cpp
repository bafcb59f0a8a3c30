#include "candump.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>

#include <fmt/format.h>

namespace lauv::can {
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
  auto all_digits = [](std::string_view s) { return std::all_of(s.begin(), s.end(), is_digit); };
  return !seconds.empty() && all_digits(seconds) && all_digits(fraction) && (dot == std::string_view::npos || !fraction.empty());
}

// After the '#': "DEADBEEF", "DE.AD", "R", "R4".
bool parse_data(std::string_view data, const CandumpFrameSyntax& syntax, CanFrame& frame, std::string& error) {
  if (!data.empty() && data.front() == '#') {
    error = "CAN FD frames are not supported";
    return false;
  }
  if (syntax.remote && !data.empty() && data.front() == 'R') {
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
    if (syntax.byte_dots && data[i] == '.') {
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

CandumpFrameKind parse_candump_frame(std::string_view text, CanFrame& frame, std::string& error, const CandumpFrameSyntax& syntax) {
  frame = CanFrame{};
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos) {
    error = "expected ID#DATA";
    return CandumpFrameKind::kMalformed;
  }
  const std::string_view id_hex = text.substr(0, hash);
  if (syntax.any_id_width ? id_hex.empty() || id_hex.size() > 8 : id_hex.size() != 3 && id_hex.size() != 8) {
    error = syntax.any_id_width ? "the ID must have 1 to 8 hex digits" : "the ID must have 3 (standard) or 8 (extended) hex digits";
    return CandumpFrameKind::kMalformed;
  }
  std::uint32_t id = 0;
  const auto [id_end, ec] = std::from_chars(id_hex.data(), id_hex.data() + id_hex.size(), id, 16);
  if (ec != std::errc() || id_end != id_hex.data() + id_hex.size()) {
    error = "the ID is not hexadecimal";
    return CandumpFrameKind::kMalformed;
  }
  frame.extended = syntax.any_id_width ? id_hex.size() > 3 : id_hex.size() == 8;
  if (!parse_data(text.substr(hash + 1), syntax, frame, error)) return CandumpFrameKind::kMalformed;

  // candump -e: an error frame is CAN_ERR_FLAG with the error classes (linux/can/error.h).
  constexpr std::uint32_t kCanErrorFlag = 0x20000000u;
  const bool error_frame = frame.extended && (id & 0xE0000000u) == kCanErrorFlag;
  if (error_frame) id &= 0x1FFFFFFFu;
  if ((frame.extended && id > 0x1FFFFFFFu) || (!frame.extended && id > 0x7FFu)) {
    error = frame.extended ? "extended ID beyond 29 bits" : "standard ID beyond 0x7FF";
    return CandumpFrameKind::kIdOutOfRange;
  }
  frame.id = id;
  frame.error = error_frame;
  return error_frame ? CandumpFrameKind::kErrorFrame : CandumpFrameKind::kFrame;
}

CandumpLineKind parse_candump_line(std::string_view line, CandumpLine& out, std::string& error) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  std::size_t pos = skip_blanks(line, 0);
  if (pos == line.size() || line[pos] == '#') return CandumpLineKind::kBlank;

  if (line[pos] != '(') {
    error = "expected '(' and the timestamp";
    return CandumpLineKind::kMalformed;
  }
  const std::size_t close = line.find(')', pos);
  if (close == std::string_view::npos) {
    error = "expected ')' after the timestamp";
    return CandumpLineKind::kMalformed;
  }
  out.timestamp = line.substr(pos + 1, close - pos - 1);
  if (!valid_timestamp(out.timestamp)) {
    error = "the timestamp must be seconds[.fraction]";
    return CandumpLineKind::kMalformed;
  }

  pos = skip_blanks(line, close + 1);
  std::size_t end = word_end(line, pos);
  if (pos == close + 1 || end == pos) {
    error = "expected the interface after the timestamp";
    return CandumpLineKind::kMalformed;
  }
  out.iface = line.substr(pos, end - pos);
  // A Linux interface name (IFNAMSIZ - 1 bytes); printable ASCII so that every report and
  // JSON line that quotes it stays valid text.
  const bool printable = std::all_of(out.iface.begin(), out.iface.end(), [](char c) { return c > 0x20 && c < 0x7F; });
  if (out.iface.size() > 15 || !printable) {
    error = "the interface must be a Linux interface name (1 to 15 printable ASCII characters)";
    return CandumpLineKind::kMalformed;
  }

  pos = skip_blanks(line, end);
  end = word_end(line, pos);
  if (end == pos) {
    error = "expected the frame (ID#DATA) after the interface";
    return CandumpLineKind::kMalformed;
  }
  out.frame_text = line.substr(pos, end - pos);
  // The direction flag, if the next word is one; whatever follows is a comment.
  pos = skip_blanks(line, end);
  const std::string_view flag = line.substr(pos, word_end(line, pos) - pos);
  out.direction = flag == "T" || flag == "R" ? flag.front() : '\0';
  switch (parse_candump_frame(out.frame_text, out.frame, error)) {
    case CandumpFrameKind::kFrame: return CandumpLineKind::kFrame;
    case CandumpFrameKind::kErrorFrame: return CandumpLineKind::kErrorFrame;
    case CandumpFrameKind::kMalformed:
    case CandumpFrameKind::kIdOutOfRange: break;
  }
  return CandumpLineKind::kMalformed;
}

bool parse_candump_stamp_ns(std::string_view text, std::int64_t& time_ns) {
  const std::size_t dot = text.find('.');
  const std::string_view whole = text.substr(0, dot);
  const std::string_view fraction = dot == std::string_view::npos ? std::string_view{} : text.substr(dot + 1);
  if (whole.empty() || whole.size() > 10 || fraction.size() > 9) return false;
  std::int64_t seconds = 0;
  auto [end, ec] = std::from_chars(whole.data(), whole.data() + whole.size(), seconds);
  if (ec != std::errc() || end != whole.data() + whole.size()) return false;
  if (seconds < 0 || seconds > kMaxCandumpStampSeconds) return false;
  std::int64_t nanos = 0;
  if (!fraction.empty()) {
    auto [fend, fec] = std::from_chars(fraction.data(), fraction.data() + fraction.size(), nanos);
    if (fec != std::errc() || fend != fraction.data() + fraction.size()) return false;
    for (std::size_t digits = fraction.size(); digits < 9; ++digits) nanos *= 10;
  }
  time_ns = seconds * 1'000'000'000 + nanos;
  return true;
}

std::int64_t candump_stamp_us(double wall_time_s) {
  const auto seconds = static_cast<long long>(std::floor(wall_time_s));
  const auto micros = static_cast<long long>(std::llround((wall_time_s - static_cast<double>(seconds)) * 1e6));
  return static_cast<std::int64_t>(seconds) * 1000000 + micros;
}

void append_candump_stamp(std::int64_t stamp_us, std::string& out) {
  const std::int64_t seconds = stamp_us >= 0 ? stamp_us / 1000000 : -((-stamp_us + 999999) / 1000000);
  const std::int64_t micros = stamp_us - seconds * 1000000;
  fmt::format_to(std::back_inserter(out), "({}.{:06d})", seconds, micros);
}

void append_candump_frame(const CanFrame& frame, std::string& out) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  const int id_digits = frame.extended || frame.error ? 8 : 3;
  const std::uint32_t id = frame.error ? 0x20000000u | (frame.id & 0x1FFFFFFFu) : frame.id;  // candump -e: CAN_ERR_FLAG
  for (int shift = 4 * (id_digits - 1); shift >= 0; shift -= 4) out += kHex[(id >> shift) & 0xFu];
  out += '#';
  if (frame.remote) {
    out += 'R';
    return;
  }
  for (int i = 0; i < frame.len; ++i) {
    const std::uint8_t b = frame.data[static_cast<std::size_t>(i)];
    out += kHex[b >> 4];
    out += kHex[b & 0xFu];
  }
}

void append_candump_line(std::int64_t stamp_us, std::string_view iface, const CanFrame& frame, char direction, std::string& out) {
  append_candump_stamp(stamp_us, out);
  out += ' ';
  out += iface;
  out += ' ';
  append_candump_frame(frame, out);
  if (direction != 0) {
    out += ' ';
    out += direction;
  }
}

std::string candump_line(double wall_time_s, std::string_view iface, const CanFrame& frame) {
  std::string line;
  append_candump_line(candump_stamp_us(wall_time_s), iface, frame, 0, line);
  line += '\n';
  return line;
}

std::string candump_time(double wall_time_s) {
  std::string stamp;
  append_candump_stamp(candump_stamp_us(wall_time_s), stamp);
  return stamp;
}

std::string candump_frame_text(const CanFrame& frame) {
  std::string text;
  append_candump_frame(frame, text);
  return text;
}

}  // namespace lauv::can
