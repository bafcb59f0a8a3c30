// The candump -l reader: timestamps to the nanosecond (parsed by can-defs/candump.h), IDs,
// lengths, interfaces, and malformed lines named by file:line.
#include "analysis/capture.h"

#include <gtest/gtest.h>

namespace lauv::bridge::analysis {
namespace {

TEST(CaptureReader, ReadsStandardExtendedRemoteAndSkipsBlankAndComments) {
  const std::string text =
      "# a comment\n"
      "(1702450000.000100) vcan0 020#0102030405060708\n"
      "\n"
      "(1702450000.000200) can1 12345678#AABB\n"
      "   \n"
      "(1702450000.000300) vcan0 7FF#R\r\n"
      "(1702450000.000400) vcan0 010#  trailing comment\n";
  const Capture c = parse_capture(text, "mem.log");
  ASSERT_EQ(c.frames.size(), 4u);
  EXPECT_EQ(c.lines, 7u);
  EXPECT_EQ(c.bad_lines, 0u);
  ASSERT_EQ(c.interfaces, (std::vector<std::string>{"vcan0", "can1"}));
  EXPECT_EQ(c.frames[0].time_ns, 1702450000000100000);
  EXPECT_EQ(c.frames[0].id, 0x020u);
  EXPECT_FALSE(c.frames[0].extended);
  EXPECT_EQ(c.frames[0].data_length, 8);
  EXPECT_EQ(c.frames[0].interface_index, 0);
  EXPECT_EQ(c.frames[1].id, 0x12345678u);
  EXPECT_TRUE(c.frames[1].extended);
  EXPECT_EQ(c.frames[1].data_length, 2);
  EXPECT_EQ(c.frames[1].interface_index, 1);
  EXPECT_TRUE(c.frames[2].remote);
  EXPECT_EQ(c.frames[2].data_length, 0);
  EXPECT_EQ(c.frames[3].data_length, 0);
}

// lauv-hil's can.log carries candump -x's direction flag: the same frames as without it.
TEST(CaptureReader, ReadsLinesWithAndWithoutTheDirectionFlag) {
  const std::string flagged =
      "(1700000000.000100) vcan0 010#0102 R\n"
      "(1700000000.000200) vcan0 101#DEADBEEF T\n"
      "(1700000000.000300) vcan0 1ABCDEF0#R T\n";
  std::string plain = flagged;
  for (const char* flag : {" R\n", " T\n"})
    for (std::size_t at; (at = plain.find(flag)) != std::string::npos;) plain.replace(at, 3, "\n");
  const Capture with = parse_capture(flagged, "flagged.log");
  const Capture without = parse_capture(plain, "plain.log");
  ASSERT_EQ(with.frames.size(), 3u);
  EXPECT_EQ(with.bad_lines, 0u);
  ASSERT_EQ(without.frames.size(), 3u);
  EXPECT_EQ(without.bad_lines, 0u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(with.frames[i].time_ns, without.frames[i].time_ns) << i;
    EXPECT_EQ(with.frames[i].id, without.frames[i].id) << i;
    EXPECT_EQ(with.frames[i].data_length, without.frames[i].data_length) << i;
    EXPECT_EQ(with.frames[i].remote, without.frames[i].remote) << i;
  }
  EXPECT_EQ(with.frames[1].id, 0x101u);
  EXPECT_EQ(with.frames[1].data_length, 4);
  EXPECT_TRUE(with.frames[2].extended);
  EXPECT_TRUE(with.frames[2].remote);
}

TEST(CaptureReader, MalformedLineIsAnErrorNamingFileAndLine) {
  const std::string text =
      "(1.000000) vcan0 020#00\n"
      "(2.000000) vcan0 020#00\n"
      "(3.000000) vcan0 02G#00\n";
  try {
    parse_capture(text, "bad.log");
    FAIL() << "no error";
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.log:3:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("hexadecimal"), std::string::npos) << e.what();
  }
}

TEST(CaptureReader, SkipBadCountsAndKeepsTheGoodLines) {
  const std::string text =
      "(1.000000) vcan0 020#00\n"
      "garbage\n"
      "(2.000000) vcan0 020#0\n"
      "(3.000000) vcan0 020#00\n";
  CaptureReadOptions options;
  options.skip_bad_lines = true;
  const Capture c = parse_capture(text, "bad.log", options);
  EXPECT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.bad_lines, 2u);
  ASSERT_EQ(c.bad_line_examples.size(), 2u);
  EXPECT_EQ(c.bad_line_examples[0].rfind("bad.log:2:", 0), 0u) << c.bad_line_examples[0];
  EXPECT_EQ(c.bad_line_examples[1].rfind("bad.log:3:", 0), 0u) << c.bad_line_examples[1];
}

TEST(CaptureReader, MissingFileNamesIt) {
  try {
    read_capture_file("/nonexistent/dir/can.log");
    FAIL() << "no error";
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/can.log"), std::string::npos) << e.what();
  }
}

}  // namespace
// Found by fuzz_candump_line: 10 digits of seconds overflowed the nanoseconds (UB) after 2262.
TEST(Capture, TimestampsBeyondNanosecondRangeAreRefused) {
  try {
    parse_capture("(1702450000.000000) vcan0 010#00\n(9702450000.000002) vcan0 012#00\n", "late.log");
    FAIL() << "no CaptureError";
  } catch (const CaptureError& e) {
    EXPECT_STREQ(e.what(), "late.log:2: the timestamp is out of range (0 to 9223372035 s, at most 9 digits of fraction) (--skip-bad counts and skips such lines)");
  }
  const Capture last = parse_capture("(9223372035.999999) vcan0 010#00\n", "last.log");
  ASSERT_EQ(last.frames.size(), 1u);
  EXPECT_EQ(last.frames[0].time_ns, 9'223'372'035'999'999'000);
}

}  // namespace lauv::bridge::analysis
