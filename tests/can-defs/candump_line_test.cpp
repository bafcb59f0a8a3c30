// The candump -l line parser of lauv-candump-decode.
#include <gtest/gtest.h>

#include "can_test_helpers.h"
#include "candump_line.h"

namespace lauv::tools {
namespace {

struct Parsed {
  LineKind kind;
  LogLine line;
  std::string error;
};

Parsed parse(std::string_view text) {
  Parsed p;
  p.kind = parse_candump_line(text, p.line, p.error);
  return p;
}

TEST(CandumpLine, StandardDataFrame) {
  const Parsed p = parse("(1702450000.123456) vcan0 123#DEADBEEF\n");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.timestamp, "1702450000.123456");
  EXPECT_EQ(p.line.iface, "vcan0");
  EXPECT_EQ(p.line.frame_text, "123#DEADBEEF");
  EXPECT_EQ(p.line.frame.id, 0x123u);
  EXPECT_FALSE(p.line.frame.extended);
  EXPECT_FALSE(p.line.frame.remote);
  EXPECT_EQ(p.line.frame.len, 4);
  EXPECT_EQ(can::test::hex(p.line.frame.data), "DEADBEEF00000000");
}

TEST(CandumpLine, ExtendedEmptyLowercaseAndDottedFrames) {
  Parsed p = parse("(1.5) can1 1ABCDEF0#0102030405060708");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_TRUE(p.line.frame.extended);
  EXPECT_EQ(p.line.frame.id, 0x1ABCDEF0u);
  EXPECT_EQ(p.line.frame.len, 8);
  p = parse("(1) can1 00000005#");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_TRUE(p.line.frame.extended);
  EXPECT_EQ(p.line.frame.id, 5u);
  EXPECT_EQ(p.line.frame.len, 0);
  p = parse("(1) can1 7ff#de.ad.be");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.frame.id, 0x7FFu);
  EXPECT_EQ(can::test::hex(p.line.frame.data, 3), "DEADBE");
}

TEST(CandumpLine, RemoteFrames) {
  Parsed p = parse("(1702450000.5) vcan0 701#R");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_TRUE(p.line.frame.remote);
  EXPECT_EQ(p.line.frame.len, 0);
  p = parse("(1702450000.5) vcan0 701#R8");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_TRUE(p.line.frame.remote);
  EXPECT_EQ(p.line.frame.len, 8);
}

TEST(CandumpLine, BlankCommentAndTrailingComment) {
  EXPECT_EQ(parse("").kind, LineKind::kBlank);
  EXPECT_EQ(parse("   \r\n").kind, LineKind::kBlank);
  EXPECT_EQ(parse("# recorded on the bench").kind, LineKind::kBlank);
  EXPECT_EQ(parse("  # indented comment").kind, LineKind::kBlank);
  const Parsed p = parse("(2.000001)\tvcan0\t123#01   # the first one\r\n");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.frame_text, "123#01");
  EXPECT_EQ(p.line.frame.len, 1);
}

// lauv-hil's can.log: candump -x's direction flag after the frame; lines without one still parse.
TEST(CandumpLine, DirectionFlagOrNone) {
  Parsed p = parse("(1700000000.123456) vcan0 123#DEADBEEF T\n");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.frame_text, "123#DEADBEEF");
  EXPECT_EQ(p.line.frame.len, 4);
  EXPECT_EQ(p.line.direction, 'T');
  p = parse("(1700000000.123456) vcan0 701#R R");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_TRUE(p.line.frame.remote);
  EXPECT_EQ(p.line.direction, 'R');
  p = parse("(1700000000.123456) vcan0 010#01\tR   # a comment after the flag");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.direction, 'R');
  p = parse("(1700000000.123456) vcan0 123#DEADBEEF");
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.direction, '\0');
  p = parse("(1700000000.123456) vcan0 123#DEADBEEF Tx");  // not a flag: a comment
  ASSERT_EQ(p.kind, LineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.direction, '\0');
}

// candump -l -e writes the controller's error frames with CAN_ERR_FLAG in the ID.
TEST(CandumpLine, ErrorFramesAreTheirOwnKind) {
  const Parsed p = parse("(1702450000.500000) can0 20000004#0004000000000000");
  ASSERT_EQ(p.kind, LineKind::kErrorFrame) << p.error;
  EXPECT_EQ(p.line.frame.id, 0x4u);  // CAN_ERR_CRTL
  EXPECT_EQ(p.line.frame.len, 8);
  EXPECT_EQ(p.line.frame.data[1], 0x04);  // CAN_ERR_CRTL_RX_WARNING
}

TEST(CandumpLine, MalformedLinesSayWhy) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"vcan0 123#00", "expected '(' and the timestamp"},
      {"(1702450000.1 vcan0 123#00", "expected ')' after the timestamp"},
      {"(17a.1) vcan0 123#00", "the timestamp must be seconds[.fraction]"},
      {"(17.) vcan0 123#00", "the timestamp must be seconds[.fraction]"},
      {"(1)vcan0 123#00", "expected the interface after the timestamp"},
      {"(1) vcan0", "expected the frame (ID#DATA) after the interface"},
      {"(1) vcan\xff 123#00", "the interface must be a Linux interface name (1 to 15 printable ASCII characters)"},
      {"(1) a_very_long_interface 123#00", "the interface must be a Linux interface name (1 to 15 printable ASCII characters)"},
      {"(1) vcan0 12300", "expected ID#DATA"},
      {"(1) vcan0 1234#00", "the ID must have 3 (standard) or 8 (extended) hex digits"},
      {"(1) vcan0 12G#00", "the ID is not hexadecimal"},
      {"(1) vcan0 800#00", "standard ID beyond 0x7FF"},
      {"(1) vcan0 40000001#00", "extended ID beyond 29 bits"},
      {"(1) vcan0 123#ABC", "the data must be pairs of hex digits"},
      {"(1) vcan0 123#XY", "the data must be pairs of hex digits"},
      {"(1) vcan0 123#000102030405060708", "more than 8 data bytes"},
      {"(1) vcan0 123##1DEAD", "CAN FD frames are not supported"},
      {"(1) vcan0 123#R9", "expected R or R<len 0..8> for a remote frame"},
  };
  for (const auto& [text, why] : cases) {
    const Parsed p = parse(text);
    EXPECT_EQ(p.kind, LineKind::kMalformed) << text;
    EXPECT_EQ(p.error, why) << text;
  }
}

}  // namespace
}  // namespace lauv::tools
