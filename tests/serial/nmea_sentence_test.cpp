// The shared NMEA layer: checksums of every spec line, the sentence builder, number and
// time formatting, and the incremental line parser (fragmentation, line ends, noise,
// checksum rules).
#include <cmath>

#include <gtest/gtest.h>

#include "nmea.h"

namespace lauv::shim::nmea {
namespace {

std::vector<Line> feed_all(LineParser& parser, const std::string& bytes) {
  std::vector<Line> out;
  parser.feed(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), out);
  return out;
}

std::vector<Line> feed_bytewise(LineParser& parser, const std::string& bytes) {
  std::vector<Line> out;
  for (char c : bytes) {
    const auto b = static_cast<std::uint8_t>(c);
    parser.feed(&b, 1, out);
  }
  return out;
}

// Every checksummed line of micromodem-lbl.md, nmea-gps.md and the captures.
const char* const kSpecLines[] = {
    "$CCCFG,SRC,1*31", "$CACFG,SRC,1*33", "$CCCFG,NRV,0*38", "$CACFG,NRV,0*3A", "$CCCFG,CTO,10*1B",
    "$CACFG,CTO,10*19", "$CCCFG,TAT,20*01", "$CACFG,TAT,20*03", "$CCCFG,XST,0*2D", "$CACFG,XST,0*2F",
    "$SNPNT,26000,5,5,2000,25000,27000,0,0,1*7E", "$SNTTA,0.3000,0.4500,,,101530.25*5D",
    "$SNTTA,,0.4500,,,101533.75*46", "$CAMPC,1,3*5E", "$CAMPR,3,1,0.2000*7F", "$CAREV,101500,AUV,0.93.0.30*0F",
    "$CCMUC,1,15,11C2*33", "$CAMUC,1,15,11C2*31", "$CATXP,2*40", "$CATXF,2*56", "$CAMUA,3,1,000A*04",
    "$CAMUC,1,3,000B*05", "$CAERR,101501,NMEA,3,Bad checksum*1D", "$SNPNT,26000,5,5,2000,27000,28000,0,0,1*73",
    "$SNTTA,0.0755,0.0935,,,063226.00*55", "$CAREV,062107,AUV,0.93.0.51*0F",
    "$PUBX,00,081350.00,4717.113210,N,00833.915187,E,546.589,G3,2.1,2.0,0.007,77.52,0.007,,0.92,1.19,0.77,9,0,0*5F",
    "$GPZDA,082710.00,16,09,2002,00,00*64", "$GPVTG,77.52,T,,M,0.004,N,0.008,K,A*06",
    "$GPVTG,45.00,T,,M,3.888,N,7.200,K,A*02", "$GPZDA,123456.00,21,08,2026,00,00*6C",
    "$PUBX,00,123456.00,4111.123400,N,00842.567800,W,52.300,G3,2.5,3.1,7.200,45.00,-0.010,,0.95,1.40,0.80,9,0,0*57",
    "$GPVTG,,T,,M,,N,,K,N*2C", "$GPZDA,000012.00,06,01,1980,00,00*62",
    "$PUBX,00,000012.00,0000.00000,N,00000.00000,E,0.000,NF,5303302,3750001,0.000,0.00,0.000,,99.99,99.99,99.99,0,0,0*"
    "2B",
    "$GNVTG,45.00,T,,M,3.888,N,7.200,K,A*1C", "$PUBX,40,VTG,0,0,0,1,0,0*5F", "$PUBX,40,ZDA,0,0,0,1,0,0*45",
    "$PUBX,40,00,0,0,0,1,0,0*1A", "$PUBX,40,GLL,0,0,0,0,0,0*5C", "$PUBX,40,GSA,0,0,0,0,0,0*4E",
    "$PUBX,40,GSV,0,0,0,0,0,0*59", "$PUBX,40,RMC,0,0,0,0,0,0*47", "$PUBX,40,GGA,0,0,0,0,0,0*5A"};

TEST(NmeaChecksum, SpecExample) {
  // micromodem-lbl.md vector 2: XOR of "CACFG,SRC,1" = 0x33.
  EXPECT_EQ(checksum("CACFG,SRC,1"), 0x33);
  EXPECT_EQ(checksum_hex(0x33), "33");
  EXPECT_EQ(checksum_hex(0x0F), "0F");
  EXPECT_EQ(checksum_hex(0xAB), "AB");  // upper case
  EXPECT_EQ(checksum(""), 0);
}

TEST(NmeaChecksum, EverySpecLineRebuildsExactly) {
  for (const char* spec : kSpecLines) {
    const std::string line(spec);
    SCOPED_TRACE(line);
    const std::string body = line.substr(1, line.size() - 4);
    EXPECT_EQ(sentence(body), line + "\r\n");
    const Line parsed = parse_line(line);
    EXPECT_EQ(parsed.status, LineStatus::kValid);
    EXPECT_TRUE(parsed.has_checksum);
    EXPECT_EQ(parsed.body, body);
  }
}

TEST(NmeaChecksum, SentenceBytesEndInCrLf) {
  const auto bytes = sentence_bytes("CATXP,2");
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()), "$CATXP,2*40\r\n");
}

TEST(NmeaLine, BadChecksumIsRejected) {
  // micromodem-lbl.md vector 17: the fault line DUNE dies on.
  EXPECT_EQ(parse_line("$CACFG,SRC,1*34").status, LineStatus::kBadChecksum);
  EXPECT_EQ(parse_line("$GPVTG,45.00,T,,M,3.888,N,7.200,K,A*03").status, LineStatus::kBadChecksum);
}

TEST(NmeaLine, LowerCaseChecksumAccepted) {
  EXPECT_EQ(parse_line("$CACFG,NRV,0*3a").status, LineStatus::kValid);
  EXPECT_EQ(parse_line("$CACFG,CTO,10*19").status, LineStatus::kValid);
}

TEST(NmeaLine, NoChecksumAcceptedUnchecked) {
  const Line l = parse_line("$CCMPC,1,3");
  EXPECT_EQ(l.status, LineStatus::kValid);
  EXPECT_FALSE(l.has_checksum);
  ASSERT_EQ(l.fields.size(), 3u);
  EXPECT_EQ(l.fields[0], "CCMPC");
  EXPECT_EQ(l.fields[2], "3");
}

TEST(NmeaLine, MisplacedOrBrokenChecksumIsMalformed) {
  EXPECT_EQ(parse_line("$CACFG,SRC,1*3").status, LineStatus::kMalformed);     // one digit
  EXPECT_EQ(parse_line("$CACFG,SRC,1*333").status, LineStatus::kMalformed);   // three
  EXPECT_EQ(parse_line("$CACFG,SRC,1*G3").status, LineStatus::kMalformed);    // not hex
  EXPECT_EQ(parse_line("$CACFG,SRC,1*").status, LineStatus::kMalformed);
  EXPECT_EQ(parse_line("$CA*FG,SRC,1*33").status, LineStatus::kMalformed);    // a second '*'
  EXPECT_EQ(parse_line("CACFG,SRC,1*33").status, LineStatus::kMalformed);     // no '$'
  EXPECT_EQ(parse_line("$").status, LineStatus::kMalformed);
  EXPECT_EQ(parse_line("").status, LineStatus::kMalformed);
}

TEST(NmeaLine, TrailingBlanksIgnored) {
  EXPECT_EQ(parse_line("$CACFG,SRC,1*33  \t").status, LineStatus::kValid);
}

TEST(NmeaLine, EmptyFieldsKept) {
  EXPECT_EQ(split_fields("SNTTA,,0.4500,,,101533.75"),
            (std::vector<std::string>{"SNTTA", "", "0.4500", "", "", "101533.75"}));
  EXPECT_EQ(split_fields("A"), (std::vector<std::string>{"A"}));
  EXPECT_EQ(split_fields("A,"), (std::vector<std::string>{"A", ""}));
}

TEST(NmeaFormat, FixedNeverWritesMinusZeroOrExponents) {
  EXPECT_EQ(fixed(0.3, 4), "0.3000");
  EXPECT_EQ(fixed(-0.01, 3), "-0.010");
  EXPECT_EQ(fixed(-0.0001, 3), "0.000");
  EXPECT_EQ(fixed(-0.0, 2), "0.00");
  EXPECT_EQ(fixed(1e12, 1), "1000000000000.0");
  EXPECT_EQ(fixed(std::nan(""), 2), "0.00");
  EXPECT_EQ(fixed(2.5, 1), "2.5");
}

TEST(NmeaFormat, ParseIntAndHex) {
  long v = 0;
  EXPECT_TRUE(parse_int("20", v));
  EXPECT_EQ(v, 20);
  EXPECT_TRUE(parse_int("-3", v));
  EXPECT_EQ(v, -3);
  EXPECT_FALSE(parse_int("", v));
  EXPECT_FALSE(parse_int("1.5", v));
  EXPECT_FALSE(parse_int("0x10", v));
  EXPECT_TRUE(is_hex("000b"));
  EXPECT_TRUE(is_hex("11C2"));
  EXPECT_FALSE(is_hex("11G2"));
  EXPECT_FALSE(is_hex(""));
}

TEST(NmeaFormat, UtcStamp) {
  // 2026-12-13T00:00:00Z, the twins' default epoch.
  const UtcStamp midnight = utc_stamp(1797120000.0, 2);
  EXPECT_EQ(midnight.hhmmss, "000000.00");
  EXPECT_EQ(midnight.year, 2026);
  EXPECT_EQ(midnight.month, 12);
  EXPECT_EQ(midnight.day, 13);
  EXPECT_EQ(utc_stamp(1797120000.0 + 10 * 3600 + 15 * 60 + 30.25, 2).hhmmss, "101530.25");
  EXPECT_EQ(utc_stamp(1797120000.0 + 10 * 3600 + 15 * 60 + 0.999, 0).hhmmss, "101500");  // a clock truncates
  EXPECT_EQ(utc_stamp(1797120000.0 - 0.5, 2).hhmmss, "235959.50");
  const UtcStamp gps_epoch = utc_stamp(315964800.0 + 12.0, 2);
  EXPECT_EQ(gps_epoch.hhmmss, "000012.00");
  EXPECT_EQ(gps_epoch.year, 1980);
  EXPECT_EQ(gps_epoch.month, 1);
  EXPECT_EQ(gps_epoch.day, 6);
  // 2026-08-21T12:34:56Z (nmea-gps.md fix epoch)
  const UtcStamp august = utc_stamp(1787315696.0, 2);
  EXPECT_EQ(august.hhmmss, "123456.00");
  EXPECT_EQ(august.day, 21);
  EXPECT_EQ(august.month, 8);
}

TEST(NmeaParser, WholeAndBytewiseGiveTheSameLines) {
  const std::string stream = "$CCCFG,SRC,1*31\r\n$CCMPC,1,3\r\n$CCCFG,NRV,0*38\r\n";
  LineParser a, b;
  const auto whole = feed_all(a, stream);
  const auto bytewise = feed_bytewise(b, stream);
  ASSERT_EQ(whole.size(), 3u);
  ASSERT_EQ(bytewise.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(whole[i].status, LineStatus::kValid);
    EXPECT_EQ(whole[i].text, bytewise[i].text);
  }
  EXPECT_EQ(whole[1].text, "$CCMPC,1,3");
}

TEST(NmeaParser, FragmentsAcrossCalls) {
  LineParser p;
  EXPECT_TRUE(feed_all(p, "$CCCF").empty());
  EXPECT_TRUE(feed_all(p, "G,SRC,").empty());
  EXPECT_TRUE(feed_all(p, "1*3").empty());
  EXPECT_TRUE(feed_all(p, "1\r").size() == 1u);
  EXPECT_TRUE(feed_all(p, "\n").empty());  // the LF after CR is not a second line
}

TEST(NmeaParser, LineEndVariants) {
  for (const char* end : {"\r\n", "\n", "\r", "\n\r", "\r\r\n"}) {
    SCOPED_TRACE(::testing::PrintToString(std::string(end)));
    LineParser p;
    const auto lines = feed_all(p, std::string("$CCCFG,SRC,1*31") + end + "$CCMPC,1,3" + end);
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0].status, LineStatus::kValid);
    EXPECT_EQ(lines[1].status, LineStatus::kValid);
    EXPECT_EQ(p.discarded_bytes(), 0u);
  }
}

TEST(NmeaParser, GarbageBeforeAndBetweenLinesIsDiscarded) {
  LineParser p;
  const std::string garbage = std::string("\x00\xff\x7e noise", 9);
  const auto lines = feed_all(p, garbage + "$CCCFG,SRC,1*31\r\n" + "junk\r\n" + "$CCCFG,NRV,0*38\r\n");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].body, "CCCFG,SRC,1");
  EXPECT_EQ(lines[1].body, "CCCFG,NRV,0");
  EXPECT_EQ(p.discarded_bytes(), 8u + 4u);  // blanks are not noise
}

TEST(NmeaParser, FreshDollarAbandonsAPartialLine) {
  LineParser p;
  const auto lines = feed_all(p, "$CCCFG,SR$CCCFG,SRC,1*31\r\n");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].status, LineStatus::kValid);
  EXPECT_EQ(lines[0].text, "$CCCFG,SRC,1*31");
  EXPECT_EQ(p.discarded_bytes(), 9u);
}

TEST(NmeaParser, BadLinesComeOutMarkedAndParsingGoesOn) {
  LineParser p;
  const auto lines = feed_all(p, "$CCCFG,SRC,1*32\r\n$CC\x01" "CFG\r\n$CCCFG,NRV,0*38\r\n");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].status, LineStatus::kBadChecksum);
  EXPECT_EQ(lines[1].status, LineStatus::kMalformed);
  EXPECT_EQ(lines[2].status, LineStatus::kValid);
}

TEST(NmeaParser, OverlongLineIsMalformedAndNextLineFine) {
  LineParser p(253);
  const std::string longline = "$CCTXD," + std::string(300, 'A');
  const auto lines = feed_all(p, longline + "\r\n$CCMPC,1,3\r\n");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].status, LineStatus::kMalformed);
  EXPECT_EQ(lines[1].status, LineStatus::kValid);
}

TEST(NmeaParser, BlankLinesProduceNothing) {
  LineParser p;
  EXPECT_TRUE(feed_all(p, "\r\n\r\n  \t\r\n\n").empty());
  EXPECT_EQ(p.discarded_bytes(), 0u);
}

TEST(NmeaParser, ClearDropsThePartialLine) {
  LineParser p;
  feed_all(p, "$CCCFG,SRC");
  p.clear();
  EXPECT_TRUE(feed_all(p, ",1*31\r\n").empty());
}

}  // namespace
}  // namespace lauv::shim::nmea
