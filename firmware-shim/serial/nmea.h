// NMEA-0183-style text sentences, shared by the GPS and Micro-Modem twins: the XOR
// checksum, a sentence builder that always produces a complete "$...*HH\r\n" line, field
// formatting without exponents or "-0", and an incremental line parser that takes the
// driver's bytes in any fragmentation and copes with CR/LF variants and line noise.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace lauv::shim::nmea {

// XOR of every character of body (the text strictly between '$' and '*').
std::uint8_t checksum(std::string_view body);
// Two upper-case hex digits.
std::string checksum_hex(std::uint8_t value);
// "$" + body + "*HH" + CR LF. body must not contain '$', '*', CR or LF.
std::string sentence(std::string_view body);
std::vector<std::uint8_t> sentence_bytes(std::string_view body);

// Splits at ',' keeping empty fields ("A,,B" -> {"A", "", "B"}).
std::vector<std::string> split_fields(std::string_view body);
// Fixed-point text with `decimals` digits after the point: no exponent, no "-0.000".
std::string fixed(double value, int decimals);
// Decimal integer (optional sign, digits only). False on anything else.
bool parse_int(std::string_view text, long& value);
bool is_hex(std::string_view text);

// A UTC instant as NMEA writes it, truncated to the shown resolution like a clock display.
struct UtcStamp {
  std::string hhmmss;  // "hhmmss" or "hhmmss.ss" (decimals digits)
  int year = 1970;
  int month = 1;
  int day = 1;
};
UtcStamp utc_stamp(double unix_time_s, int decimals);

enum class LineStatus {
  kValid,        // starts with '$'; no checksum, or a matching one
  kBadChecksum,  // "*HH" present but does not match
  kMalformed,    // misplaced '*', non-hex digits, control bytes, too long, empty
};

struct Line {
  LineStatus status = LineStatus::kMalformed;
  std::string text;                 // as received from '$' on, without the line end
  std::string body;                 // between '$' and '*' (or the end when unchecked)
  bool has_checksum = false;
  std::vector<std::string> fields;  // body split at ','; fields[0] is the address ("CCCFG", "PUBX")
};

// Turns a byte stream into lines. A line starts at '$' and ends at CR or LF (so CR LF,
// LF, CR and LF CR all work); blanks around it are ignored; bytes outside a line and a
// line abandoned by a fresh '$' are discarded noise. Lines longer than max_line_bytes
// (terminator excluded) come out as malformed.
class LineParser {
 public:
  explicit LineParser(std::size_t max_line_bytes = 253);
  void feed(const std::uint8_t* data, std::size_t n, std::vector<Line>& out);
  void clear();  // drops a partial line
  std::uint64_t discarded_bytes() const { return discarded_bytes_; }

 private:
  void finish_line(std::vector<Line>& out);

  std::size_t max_line_bytes_;
  bool in_line_ = false;
  bool overflow_ = false;
  bool control_byte_ = false;
  std::string buffer_;
  std::uint64_t discarded_bytes_ = 0;
};

// Validates one complete line (starting with '$', no line end) the way the parser does.
Line parse_line(std::string_view text);

}  // namespace lauv::shim::nmea
