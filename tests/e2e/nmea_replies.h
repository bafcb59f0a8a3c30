// NMEA-0183 lines (Micro-Modem, GPS) as the on-board driver reads them off its pty.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "run_logs.h"

namespace lauv::test {

struct NmeaLine {
  std::string text;  // without CR LF
  double first_byte_s = 0, last_byte_s = 0;
  std::size_t bytes = 0;  // with CR LF
};

// Splits a stream into CR LF lines; every byte must belong to a complete "$...*HH\r\n".
std::vector<NmeaLine> nmea_lines(const StampedStream& s, std::vector<std::string>& problems);
// The fields after the '$' (the address first), the checksum left out.
std::vector<std::string> fields_of(const std::string& text);
// "$BODY*HH\r\n".
std::string with_checksum(const std::string& body);

}  // namespace lauv::test
