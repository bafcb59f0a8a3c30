#include "nmea.h"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

namespace lauv::shim::nmea {

namespace {
bool is_blank(std::uint8_t c) { return c == ' ' || c == '\t'; }
bool is_line_end(std::uint8_t c) { return c == '\r' || c == '\n'; }
bool is_printable(std::uint8_t c) { return c >= 0x20 && c <= 0x7E; }

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}
}  // namespace

std::uint8_t checksum(std::string_view body) {
  std::uint8_t x = 0;
  for (char c : body) x = static_cast<std::uint8_t>(x ^ static_cast<std::uint8_t>(c));
  return x;
}

std::string checksum_hex(std::uint8_t value) { return fmt::format("{:02X}", value); }

std::string sentence(std::string_view body) {
  return fmt::format("${}*{}\r\n", body, checksum_hex(checksum(body)));
}

std::vector<std::uint8_t> sentence_bytes(std::string_view body) {
  const std::string s = sentence(body);
  return {s.begin(), s.end()};
}

std::vector<std::string> split_fields(std::string_view body) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = body.find(',', start);
    if (comma == std::string_view::npos) {
      fields.emplace_back(body.substr(start));
      return fields;
    }
    fields.emplace_back(body.substr(start, comma - start));
    start = comma + 1;
  }
}

std::string fixed(double value, int decimals) {
  if (!std::isfinite(value)) value = 0.0;
  std::string s = fmt::format("{:.{}f}", value, decimals);
  // A value that rounds to zero is written without its sign.
  if (s.front() == '-' && s.find_first_not_of("0.", 1) == std::string::npos) s.erase(0, 1);
  return s;
}

bool parse_int(std::string_view text, long& value) {
  std::size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) negative = text[i++] == '-';
  if (i == text.size() || text.size() - i > 12) return false;
  long v = 0;
  for (; i < text.size(); ++i) {
    if (text[i] < '0' || text[i] > '9') return false;
    v = v * 10 + (text[i] - '0');
  }
  value = negative ? -v : v;
  return true;
}

bool is_hex(std::string_view text) {
  if (text.empty()) return false;
  for (char c : text)
    if (hex_value(c) < 0) return false;
  return true;
}

UtcStamp utc_stamp(double unix_time_s, int decimals) {
  long long scale = 1;
  for (int i = 0; i < decimals; ++i) scale *= 10;
  // The small margin keeps 0.25 s from printing as .24 after a binary rounding error.
  const auto units = static_cast<long long>(std::floor(unix_time_s * static_cast<double>(scale) + 1e-6));
  long long seconds = units / scale, fraction = units % scale;
  if (fraction < 0) {
    fraction += scale;
    --seconds;
  }
  long long days = seconds / 86400, second_of_day = seconds % 86400;
  if (second_of_day < 0) {
    second_of_day += 86400;
    --days;
  }
  using namespace std::chrono;
  const year_month_day date{sys_days{std::chrono::days{days}}};
  UtcStamp stamp;
  stamp.year = static_cast<int>(date.year());
  stamp.month = static_cast<int>(static_cast<unsigned>(date.month()));
  stamp.day = static_cast<int>(static_cast<unsigned>(date.day()));
  stamp.hhmmss = fmt::format("{:02}{:02}{:02}", second_of_day / 3600, second_of_day / 60 % 60, second_of_day % 60);
  if (decimals > 0) stamp.hhmmss += fmt::format(".{:0{}}", fraction, decimals);
  return stamp;
}

Line parse_line(std::string_view text) {
  Line line;
  line.text = std::string(text);
  while (!text.empty() && is_blank(static_cast<std::uint8_t>(text.back()))) text.remove_suffix(1);
  if (text.size() < 2 || text.front() != '$') return line;
  for (char c : text)
    if (!is_printable(static_cast<std::uint8_t>(c))) return line;
  std::string_view body = text.substr(1);
  const std::size_t star = body.rfind('*');
  if (star != std::string_view::npos) {
    // The checksum must be exactly the last three characters: '*' and two hex digits.
    if (star + 3 != body.size() || !is_hex(body.substr(star + 1))) return line;
    const auto sent = static_cast<std::uint8_t>(hex_value(body[star + 1]) * 16 + hex_value(body[star + 2]));
    body = body.substr(0, star);
    line.has_checksum = true;
    line.body = std::string(body);
    line.fields = split_fields(body);
    if (body.empty() || body.find('*') != std::string_view::npos || body.find('$') != std::string_view::npos)
      return line;
    line.status = checksum(body) == sent ? LineStatus::kValid : LineStatus::kBadChecksum;
    return line;
  }
  line.body = std::string(body);
  line.fields = split_fields(body);
  if (body.find('$') != std::string_view::npos) return line;
  line.status = LineStatus::kValid;
  return line;
}

LineParser::LineParser(std::size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {}

void LineParser::clear() {
  if (in_line_) discarded_bytes_ += buffer_.size();
  in_line_ = overflow_ = control_byte_ = false;
  buffer_.clear();
}

void LineParser::finish_line(std::vector<Line>& out) {
  if (overflow_ || control_byte_) {
    Line line;
    line.text = buffer_;
    out.push_back(std::move(line));
  } else {
    out.push_back(parse_line(buffer_));
  }
  in_line_ = overflow_ = control_byte_ = false;
  buffer_.clear();
}

void LineParser::feed(const std::uint8_t* data, std::size_t n, std::vector<Line>& out) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t c = data[i];
    if (c == '$') {
      // A fresh start: whatever was pending was a fragment of a line we lost.
      clear();
      in_line_ = true;
      buffer_.push_back('$');
      continue;
    }
    if (!in_line_) {
      if (!is_line_end(c) && !is_blank(c)) ++discarded_bytes_;
      continue;
    }
    if (is_line_end(c)) {
      finish_line(out);
      continue;
    }
    if (!is_printable(c) && !is_blank(c)) control_byte_ = true;
    if (buffer_.size() >= max_line_bytes_) {
      overflow_ = true;
      continue;
    }
    buffer_.push_back(static_cast<char>(c));
  }
}

}  // namespace lauv::shim::nmea
