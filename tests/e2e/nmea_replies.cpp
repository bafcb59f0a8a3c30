#include "nmea_replies.h"

#include <cstdint>
#include <sstream>

#include <fmt/format.h>

namespace lauv::test {

std::vector<NmeaLine> nmea_lines(const StampedStream& s, std::vector<std::string>& problems) {
  std::vector<NmeaLine> out;
  std::size_t start = 0;
  while (start < s.bytes.size()) {
    const std::size_t end = s.bytes.find("\r\n", start);
    if (end == std::string::npos) {
      problems.push_back("unterminated tail: " + s.bytes.substr(start, 60));
      break;
    }
    NmeaLine l{s.bytes.substr(start, end - start), s.t[start], s.t[end + 1], end + 2 - start};
    const std::size_t star = l.text.rfind('*');
    if (l.text.empty() || l.text[0] != '$' || star == std::string::npos || star + 3 != l.text.size()) {
      problems.push_back("malformed: " + l.text);
    } else {
      std::uint8_t x = 0;
      for (std::size_t i = 1; i < star; ++i) x = static_cast<std::uint8_t>(x ^ static_cast<std::uint8_t>(l.text[i]));
      if (fmt::format("{:02X}", x) != l.text.substr(star + 1)) problems.push_back("bad checksum: " + l.text);
      if (l.bytes > 255) problems.push_back("longer than 255 bytes: " + l.text);
    }
    out.push_back(l);
    start = end + 2;
  }
  return out;
}

std::vector<std::string> fields_of(const std::string& text) {
  std::vector<std::string> f;
  const std::size_t star = text.rfind('*');
  std::stringstream in(text.substr(1, star == std::string::npos ? std::string::npos : star - 1));
  std::string field;
  while (std::getline(in, field, ',')) f.push_back(field);
  if (!text.empty() && text[star == std::string::npos ? text.size() - 1 : star - 1] == ',') f.push_back("");
  return f;
}

std::string with_checksum(const std::string& body) {
  std::uint8_t x = 0;
  for (const char c : body) x = static_cast<std::uint8_t>(x ^ static_cast<std::uint8_t>(c));
  return fmt::format("${}*{:02X}\r\n", body, x);
}

}  // namespace lauv::test
