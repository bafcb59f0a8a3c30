// The NMEA serial twins (GPS, Micro-Modem) on the serial bench (serial_bench.h): the world
// they are tested in, a checker that every write is one complete, valid sentence, and the
// lines of a capture record or a write.
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nmea.h"
#include "serial_bench.h"

namespace lauv::test::nmea_twins {

namespace nmea = shim::nmea;

// The vehicle at 5 m depth, at rest, in the shipped environment.
inline SerialWorld nmea_world() { return SerialWorld(sim::Vector3(0, 0, 5)); }

// Every write is exactly one sentence: '$', printable text, "*HH" matching, CR LF, <= 255 bytes.
inline void expect_all_well_formed(const RecordingSink& sink) {
  for (const auto& w : sink.writes) {
    SCOPED_TRACE(w.text);
    ASSERT_GE(w.text.size(), 6u);
    EXPECT_LE(w.text.size(), 255u);
    EXPECT_EQ(w.text.front(), '$');
    ASSERT_TRUE(w.text.ends_with("\r\n"));
    const std::string line = w.text.substr(0, w.text.size() - 2);
    EXPECT_EQ(line.find_first_of("\r\n"), std::string::npos);
    const nmea::Line parsed = nmea::parse_line(line);
    EXPECT_EQ(parsed.status, nmea::LineStatus::kValid);
    EXPECT_TRUE(parsed.has_checksum);
    const std::size_t star = line.rfind('*');
    ASSERT_EQ(star + 3, line.size());
    EXPECT_EQ(line.substr(star + 1), nmea::checksum_hex(nmea::checksum(line.substr(1, star - 1))));
  }
}

// Splits a capture record or a write into its lines (without the line ends).
inline std::vector<std::string> lines_of(const std::string& bytes) {
  std::vector<std::string> out;
  std::string current;
  for (char c : bytes) {
    if (c == '\r' || c == '\n') {
      if (!current.empty()) out.push_back(current);
      current.clear();
    } else {
      current.push_back(c);
    }
  }
  if (!current.empty()) out.push_back(current);
  return out;
}

}  // namespace lauv::test::nmea_twins
