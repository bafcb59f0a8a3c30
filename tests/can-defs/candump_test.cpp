// can-defs/candump.h: the candump -l lines every log, reader and tool shares, read and written.
#include <gtest/gtest.h>

#include "can_test_helpers.h"
#include "can_error_frame.h"
#include "candump.h"

namespace lauv::can {
namespace {

struct Parsed {
  CandumpLineKind kind;
  CandumpLine line;
  std::string error;
};

Parsed parse(std::string_view text) {
  Parsed p;
  p.kind = parse_candump_line(text, p.line, p.error);
  return p;
}

TEST(CandumpLine, StandardDataFrame) {
  const Parsed p = parse("(1702450000.123456) vcan0 123#DEADBEEF\n");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.timestamp, "1702450000.123456");
  EXPECT_EQ(p.line.iface, "vcan0");
  EXPECT_EQ(p.line.frame_text, "123#DEADBEEF");
  EXPECT_EQ(p.line.frame.id, 0x123u);
  EXPECT_FALSE(p.line.frame.extended);
  EXPECT_FALSE(p.line.frame.remote);
  EXPECT_EQ(p.line.frame.len, 4);
  EXPECT_EQ(test::hex(p.line.frame.data), "DEADBEEF00000000");
}

TEST(CandumpLine, ExtendedEmptyLowercaseAndDottedFrames) {
  Parsed p = parse("(1.5) can1 1ABCDEF0#0102030405060708");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_TRUE(p.line.frame.extended);
  EXPECT_EQ(p.line.frame.id, 0x1ABCDEF0u);
  EXPECT_EQ(p.line.frame.len, 8);
  p = parse("(1) can1 00000005#");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_TRUE(p.line.frame.extended);
  EXPECT_EQ(p.line.frame.id, 5u);
  EXPECT_EQ(p.line.frame.len, 0);
  p = parse("(1) can1 7ff#de.ad.be");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.frame.id, 0x7FFu);
  EXPECT_EQ(test::hex(p.line.frame.data, 3), "DEADBE");
}

TEST(CandumpLine, RemoteFrames) {
  Parsed p = parse("(1702450000.5) vcan0 701#R");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_TRUE(p.line.frame.remote);
  EXPECT_EQ(p.line.frame.len, 0);
  p = parse("(1702450000.5) vcan0 701#R8");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_TRUE(p.line.frame.remote);
  EXPECT_EQ(p.line.frame.len, 8);
}

TEST(CandumpLine, BlankCommentAndTrailingComment) {
  EXPECT_EQ(parse("").kind, CandumpLineKind::kBlank);
  EXPECT_EQ(parse("   \r\n").kind, CandumpLineKind::kBlank);
  EXPECT_EQ(parse("# recorded on the bench").kind, CandumpLineKind::kBlank);
  EXPECT_EQ(parse("  # indented comment").kind, CandumpLineKind::kBlank);
  const Parsed p = parse("(2.000001)\tvcan0\t123#01   # the first one\r\n");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.frame_text, "123#01");
  EXPECT_EQ(p.line.frame.len, 1);
}

// lauv-hil's can.log: candump -x's direction flag after the frame; lines without one still parse.
TEST(CandumpLine, DirectionFlagOrNone) {
  Parsed p = parse("(1700000000.123456) vcan0 123#DEADBEEF T\n");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.frame_text, "123#DEADBEEF");
  EXPECT_EQ(p.line.frame.len, 4);
  EXPECT_EQ(p.line.direction, 'T');
  p = parse("(1700000000.123456) vcan0 701#R R");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_TRUE(p.line.frame.remote);
  EXPECT_EQ(p.line.direction, 'R');
  p = parse("(1700000000.123456) vcan0 010#01\tR   # a comment after the flag");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.direction, 'R');
  p = parse("(1700000000.123456) vcan0 123#DEADBEEF");
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.direction, '\0');
  p = parse("(1700000000.123456) vcan0 123#DEADBEEF Tx");  // not a flag: a comment
  ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << p.error;
  EXPECT_EQ(p.line.direction, '\0');
}

// candump -l -e writes the controller's error frames with CAN_ERR_FLAG in the ID.
TEST(CandumpLine, ErrorFramesAreTheirOwnKind) {
  const Parsed p = parse("(1702450000.500000) can0 20000004#0004000000000000");
  ASSERT_EQ(p.kind, CandumpLineKind::kErrorFrame) << p.error;
  EXPECT_EQ(p.line.frame.id, 0x4u);  // CAN_ERR_CRTL
  EXPECT_EQ(p.line.frame.len, 8);
  EXPECT_EQ(p.line.frame.data[1], 0x04);  // CAN_ERR_CRTL_RX_WARNING
  EXPECT_TRUE(p.line.frame.error);
  // Written back as candump writes it: the flag in the 8-digit ID.
  EXPECT_EQ(candump_frame_text(p.line.frame), "20000004#0004000000000000");
  CanFrame crc = bus_error_frame(BusErrorType::kCrc, 16, 1);
  EXPECT_EQ(candump_frame_text(crc), "20000288#0000000800001001");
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
    EXPECT_EQ(p.kind, CandumpLineKind::kMalformed) << text;
    EXPECT_EQ(p.error, why) << text;
  }
}

TEST(CandumpStamp, ParsesToExactNanoseconds) {
  std::int64_t t = 0;
  ASSERT_TRUE(parse_candump_stamp_ns("1702450000.123456", t));
  EXPECT_EQ(t, 1702450000123456000);
  ASSERT_TRUE(parse_candump_stamp_ns("12.5", t));
  EXPECT_EQ(t, 12500000000);
  ASSERT_TRUE(parse_candump_stamp_ns("7", t));
  EXPECT_EQ(t, 7000000000);
  ASSERT_TRUE(parse_candump_stamp_ns("0.000000001", t));
  EXPECT_EQ(t, 1);
  EXPECT_FALSE(parse_candump_stamp_ns("0.0000000001", t));  // beyond nanoseconds
  EXPECT_FALSE(parse_candump_stamp_ns("12345678901.0", t));  // beyond 10 digits of seconds
  EXPECT_FALSE(parse_candump_stamp_ns("9223372036.0", t));   // beyond the int64 nanoseconds
}

// A fault scenario's frame: any ID width up to 8 digits, but no remote frame and no dots.
TEST(CandumpFrame, FaultScenarioSyntax) {
  constexpr CandumpFrameSyntax kScenario{.any_id_width = true, .remote = false, .byte_dots = false};
  CanFrame f;
  std::string error;
  ASSERT_EQ(parse_candump_frame("12#01", f, error, kScenario), CandumpFrameKind::kFrame) << error;
  EXPECT_EQ(f.id, 0x12u);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.len, 1);
  ASSERT_EQ(parse_candump_frame("0010#", f, error, kScenario), CandumpFrameKind::kFrame) << error;
  EXPECT_EQ(f.id, 0x10u);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.len, 0);
  EXPECT_EQ(parse_candump_frame("12#01", f, error), CandumpFrameKind::kMalformed);  // candump's own: 3 or 8 digits
  for (const char* bad : {"123#R", "123#DE.AD", "#00", "123456789#00", "123#0", "123#000102030405060708", "12#ZZ", "123##00"})
    EXPECT_EQ(parse_candump_frame(bad, f, error, kScenario), CandumpFrameKind::kMalformed) << bad;
  ASSERT_EQ(parse_candump_frame("800#00", f, error, kScenario), CandumpFrameKind::kIdOutOfRange);
  EXPECT_FALSE(f.extended);
  ASSERT_EQ(parse_candump_frame("FFFFFFFF#", f, error, kScenario), CandumpFrameKind::kIdOutOfRange);
  EXPECT_TRUE(f.extended);
  // The text is checked before the ID's range.
  EXPECT_EQ(parse_candump_frame("FFF#ZZ", f, error, kScenario), CandumpFrameKind::kMalformed);
}

CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  for (std::uint8_t b : bytes) f.data[f.len++] = b;
  return f;
}

TEST(CandumpWriting, LinesAsCandumpWritesThem) {
  EXPECT_EQ(candump_line(1702450000.123456, "vcan0", frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF})), "(1702450000.123456) vcan0 123#DEADBEEF\n");
  EXPECT_EQ(candump_line(1.0, "can1", frame(0x1ABCDEF0, {0x01, 0x02}, true)), "(1.000000) can1 1ABCDEF0#0102\n");
  CanFrame remote = frame(0x701, {});
  remote.remote = true;
  remote.len = 4;
  EXPECT_EQ(candump_frame_text(remote), "701#R");
  EXPECT_EQ(candump_frame_text(frame(0x5, {})), "005#");
  EXPECT_EQ(candump_time(1702450000.9999996), "(1702450001.000000)");
  EXPECT_EQ(candump_time(-0.25), "(-1.750000)");
  EXPECT_EQ(candump_stamp_us(1702450000.5), 1702450000500000);
  std::string line = "x";
  append_candump_line(1702450000123456, "vcan0", frame(0x010, {0xAB}), 'T', line);
  EXPECT_EQ(line, "x(1702450000.123456) vcan0 010#AB T");
  line.clear();
  append_candump_line(7, "vcan0", frame(0x010, {}), 'R', line);
  EXPECT_EQ(line, "(0.000007) vcan0 010# R");
}

// What is written reads back as the same frame, with its flag.
TEST(CandumpWriting, ReadsBackAsWritten) {
  CanFrame remote = frame(0x123, {}, true);
  remote.remote = true;
  for (const CanFrame& written : {frame(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8}), frame(0x000, {}), frame(0x1FFFFFFF, {0xFF}, true), remote}) {
    std::string text;
    append_candump_line(1702450000000001, "vcan0", written, 'R', text);
    const Parsed p = parse(text);
    ASSERT_EQ(p.kind, CandumpLineKind::kFrame) << text << ": " << p.error;
    EXPECT_EQ(p.line.timestamp, "1702450000.000001");
    EXPECT_EQ(p.line.direction, 'R');
    EXPECT_EQ(p.line.frame.id, written.id);
    EXPECT_EQ(p.line.frame.extended, written.extended);
    EXPECT_EQ(p.line.frame.remote, written.remote);
    EXPECT_EQ(p.line.frame.len, written.len);
    EXPECT_EQ(p.line.frame.data, written.data);
  }
}

}  // namespace
}  // namespace lauv::can
