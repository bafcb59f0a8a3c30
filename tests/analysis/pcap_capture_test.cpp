// `lauv-hil jitter`'s pcap and pcapng reader: the format told by its magic, both byte orders,
// the interfaces' names and clocks (if_tsresol decimal and binary, if_tsoffset), classic pcap
// at micro- and nanoseconds, SocketCAN's ID and flags, error frames and other link types
// counted apart, and malformed files named by file and byte offset.
#include "analysis/pcap_capture.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "logging/pcapng_blocks.h"

namespace lauv::bridge::analysis {
namespace {

namespace png = bridge::pcapng;

// A little byte builder in either byte order.
struct Bytes {
  explicit Bytes(bool big) : big_endian(big) {}
  bool big_endian;
  std::string s;
  Bytes& u8(std::uint8_t v) {
    s += static_cast<char>(v);
    return *this;
  }
  Bytes& u16(std::uint16_t v) {
    return big_endian ? u8(static_cast<std::uint8_t>(v >> 8)).u8(static_cast<std::uint8_t>(v))
                      : u8(static_cast<std::uint8_t>(v)).u8(static_cast<std::uint8_t>(v >> 8));
  }
  Bytes& u32(std::uint32_t v) {
    return big_endian ? u16(static_cast<std::uint16_t>(v >> 16)).u16(static_cast<std::uint16_t>(v))
                      : u16(static_cast<std::uint16_t>(v)).u16(static_cast<std::uint16_t>(v >> 16));
  }
  Bytes& raw(const std::string& r) {
    s += r;
    return *this;
  }
};

// SocketCAN's 16 bytes: the ID big-endian whatever the file's byte order.
std::string socketcan(std::uint32_t id_and_flags, std::uint8_t len, std::vector<std::uint8_t> data = {}) {
  Bytes b{true};
  b.u32(id_and_flags).u8(len).u8(0).u8(0).u8(0);
  for (std::size_t i = 0; i < 8; ++i) b.u8(i < data.size() ? data[i] : 0);
  return b.s;
}

std::string block(bool big_endian, std::uint32_t type, const std::string& body) {
  Bytes b{big_endian};
  const auto length = static_cast<std::uint32_t>(12 + body.size());
  b.u32(type).u32(length).raw(body).u32(length);
  return b.s;
}

std::string section_header(bool big_endian) {
  Bytes body{big_endian};
  body.u32(png::kByteOrderMagic).u16(1).u16(0).u32(0xFFFFFFFF).u32(0xFFFFFFFF);
  return block(big_endian, png::kSectionHeaderBlock, body.s);
}

std::string interface(bool big_endian, std::uint16_t link_type, const std::string& name, int tsresol = -1,
                      std::int64_t tsoffset_s = 0) {
  Bytes body{big_endian};
  body.u16(link_type).u16(0).u32(0);
  if (!name.empty()) {
    body.u16(png::kIfName).u16(static_cast<std::uint16_t>(name.size())).raw(name);
    while (body.s.size() % 4 != 0) body.u8(0);
  }
  if (tsresol >= 0) body.u16(png::kIfTimestampResolution).u16(1).u8(static_cast<std::uint8_t>(tsresol)).u8(0).u8(0).u8(0);
  if (tsoffset_s != 0) {
    body.u16(png::kIfTimestampOffset).u16(8);
    const auto v = static_cast<std::uint64_t>(tsoffset_s);
    if (big_endian) body.u32(static_cast<std::uint32_t>(v >> 32)).u32(static_cast<std::uint32_t>(v));
    else body.u32(static_cast<std::uint32_t>(v)).u32(static_cast<std::uint32_t>(v >> 32));
  }
  body.u16(0).u16(0);
  return block(big_endian, png::kInterfaceDescriptionBlock, body.s);
}

std::string packet(bool big_endian, std::uint32_t interface_id, std::uint64_t ticks, const std::string& data) {
  Bytes body{big_endian};
  body.u32(interface_id).u32(static_cast<std::uint32_t>(ticks >> 32)).u32(static_cast<std::uint32_t>(ticks));
  body.u32(static_cast<std::uint32_t>(data.size())).u32(static_cast<std::uint32_t>(data.size())).raw(data);
  while (body.s.size() % 4 != 0) body.u8(0);
  return block(big_endian, png::kEnhancedPacketBlock, body.s);
}

TEST(PcapFormat, ToldByTheMagic) {
  EXPECT_EQ(capture_format_of(std::string("\x0A\x0D\x0D\x0A", 4)), CaptureFormat::kPcapng);
  EXPECT_EQ(capture_format_of(std::string("\xD4\xC3\xB2\xA1", 4)), CaptureFormat::kPcap);
  EXPECT_EQ(capture_format_of(std::string("\xA1\xB2\xC3\xD4", 4)), CaptureFormat::kPcap);
  EXPECT_EQ(capture_format_of(std::string("\x4D\x3C\xB2\xA1", 4)), CaptureFormat::kPcap);  // nanoseconds
  EXPECT_EQ(capture_format_of("(170"), CaptureFormat::kCandump);
  EXPECT_EQ(capture_format_of("\x0A\x0D"), CaptureFormat::kCandump);  // too short for a magic
}

TEST(PcapngReader, WriterBlocksReadBackWithNamesFlagsAndMicroseconds) {
  std::string file;
  png::append_section_header(file, "test");
  png::append_can_interface(file, "can0", png::kMicrosecondResolution);
  png::append_can_interface(file, "vcan1", png::kMicrosecondResolution);
  can::CanFrame standard;
  standard.id = 0x123;
  standard.len = 3;
  can::CanFrame extended;
  extended.id = 0x1F334455;
  extended.extended = true;
  extended.len = 8;
  can::CanFrame remote;
  remote.id = 0x7FF;
  remote.remote = true;
  remote.len = 4;
  png::append_can_packet(file, 1, 1700000000000001, standard, png::kDirectionInbound, "t_sim=0.000001");
  png::append_can_packet(file, 0, 1700000000500000, extended, png::kDirectionOutbound, "");
  png::append_can_packet(file, 1, 1700000001000000, remote, png::kDirectionOutbound, "t_sim=1");
  const Capture c = parse_pcap_capture(file, "mem.pcapng");
  EXPECT_EQ(c.format, "pcapng");
  EXPECT_EQ(c.lines, 3u);
  EXPECT_EQ(c.bad_lines, 0u);
  EXPECT_EQ(c.interfaces, (std::vector<std::string>{"vcan1", "can0"}));  // in order of their first frame
  ASSERT_EQ(c.frames.size(), 3u);
  EXPECT_EQ(c.frames[0].time_ns, 1700000000000001000);
  EXPECT_EQ(c.frames[0].id, 0x123u);
  EXPECT_EQ(c.frames[0].data_length, 3);
  EXPECT_FALSE(c.frames[0].extended);
  EXPECT_EQ(c.frames[0].interface_index, 0);
  EXPECT_EQ(c.frames[1].id, 0x1F334455u);
  EXPECT_TRUE(c.frames[1].extended);
  EXPECT_EQ(c.frames[1].data_length, 8);
  EXPECT_EQ(c.frames[1].interface_index, 1);
  EXPECT_TRUE(c.frames[2].remote);
  EXPECT_EQ(c.frames[2].data_length, 0);  // no data on the wire
}

TEST(PcapngReader, BigEndianSectionsTimeResolutionsAndOffsetsAndSkippedBlocks) {
  const bool be = true;
  std::string file = section_header(be);
  file += interface(be, png::kLinkTypeCanSocketCan, "", 9);             // nanoseconds, unnamed: "if0"
  file += interface(be, png::kLinkTypeCanSocketCan, "can1", 0x80 | 10, 1000);  // 2^-10 s, +1000 s
  file += interface(be, png::kLinkTypeCanSocketCan, "can2");             // default: microseconds
  file += block(be, 5, std::string(16, '\0'));                           // Interface Statistics: skipped
  file += packet(be, 0, 1700000000123456789ULL, socketcan(0x020, 8));
  file += packet(be, 1, 1024 * 5 + 512, socketcan(0x021, 1));            // 5.5 s + 1000 s
  file += packet(be, 2, 42, socketcan(0x022, 0));
  // A second section, little-endian: its interface ids start again.
  file += section_header(false);
  file += interface(false, png::kLinkTypeCanSocketCan, "can1", 3);        // milliseconds
  file += packet(false, 0, 7, socketcan(0x023, 2));
  const Capture c = parse_pcap_capture(file, "be.pcapng");
  ASSERT_EQ(c.frames.size(), 4u);
  EXPECT_EQ(c.interfaces, (std::vector<std::string>{"if0", "can1", "can2"}));
  EXPECT_EQ(c.frames[0].time_ns, 1700000000123456789);
  EXPECT_EQ(c.frames[1].time_ns, 1005500000000);
  EXPECT_EQ(c.frames[2].time_ns, 42000);
  EXPECT_EQ(c.frames[3].time_ns, 7000000);
  EXPECT_EQ(c.frames[3].interface_index, 1);  // the same name: the same interface
  EXPECT_EQ(c.frames[3].id, 0x023u);
}

TEST(PcapngReader, ErrorFramesAndOtherLinkTypesAreCountedApart) {
  std::string file = section_header(false);
  file += interface(false, 1, "eth0");  // LINKTYPE_ETHERNET
  file += interface(false, png::kLinkTypeCanSocketCan, "can0");
  file += packet(false, 0, 1, std::string(60, 'x'));
  file += packet(false, 1, 2, socketcan(png::kCanErrFlag | 0x40, 8));  // bus-off
  file += packet(false, 1, 3, socketcan(0x100, 1));
  const Capture c = parse_pcap_capture(file, "mixed.pcapng");
  EXPECT_EQ(c.lines, 3u);
  EXPECT_EQ(c.other_packets, 2u);
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0].id, 0x100u);
}

std::string error_of(const std::string& bytes, const CaptureReadOptions& options = {}) {
  try {
    parse_pcap_capture(bytes, "bad.pcapng", options);
  } catch (const CaptureError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PcapngReader, MalformedBlocksNameTheFileAndTheByteOffset) {
  const std::string good = section_header(false) + interface(false, png::kLinkTypeCanSocketCan, "can0");
  const std::size_t at = good.size();
  const std::string one = packet(false, 0, 1, socketcan(0x100, 1));
  // Cut in the middle of a block.
  EXPECT_EQ(error_of(good + one.substr(0, 30)),
            "bad.pcapng: byte offset " + std::to_string(at) +
                ": block type 0x00000006 of 48 bytes runs past the end of the file (30 bytes left): the file is cut");
  EXPECT_EQ(error_of(good + one.substr(0, 8)),
            "bad.pcapng: byte offset " + std::to_string(at) + ": 8 bytes left, fewer than a block's 12: the file is cut");
  // A trailing length that disagrees.
  std::string wrong_trailer = one;
  wrong_trailer[wrong_trailer.size() - 4] = 52;
  EXPECT_EQ(error_of(good + wrong_trailer),
            "bad.pcapng: byte offset " + std::to_string(at) + ": block type 0x00000006: its length 48 and its trailing copy 52 differ");
  // A length that is not a multiple of 4.
  std::string odd = one;
  odd[4] = 49;
  EXPECT_EQ(error_of(good + odd),
            "bad.pcapng: byte offset " + std::to_string(at) + ": block type 0x00000006 has length 49 (at least 12, a multiple of 4)");
  // A packet on an interface the section does not describe.
  EXPECT_EQ(error_of(good + packet(false, 3, 1, socketcan(0x100, 1))),
            "bad.pcapng: byte offset " + std::to_string(at) + ": packet on interface 3, but the section describes 1 interface(s)");
  // A bad byte-order magic.
  std::string shb = section_header(false);
  shb[8] = 0x11;
  EXPECT_EQ(error_of(shb), "bad.pcapng: byte offset 8: Section Header Block with byte-order magic 0x1A2B3C11, not 0x1A2B3C4D");
  // An option running past its block.
  std::string idb = interface(false, png::kLinkTypeCanSocketCan, "can0");
  idb[18] = 40;  // if_name's length
  EXPECT_EQ(error_of(section_header(false) + idb), "bad.pcapng: byte offset 44: option 2 of 40 bytes runs past its block");
}

TEST(PcapngReader, ABadPacketStopsTheReadUnlessSkipped) {
  std::string file = section_header(false) + interface(false, png::kLinkTypeCanSocketCan, "can0");
  file += packet(false, 0, 1, socketcan(0x100, 1));
  const std::size_t at = file.size();
  file += packet(false, 0, 2, std::string(5, '\0'));  // shorter than the SocketCAN header
  file += packet(false, 0, 3, socketcan(0x101, 9));  // not a classic frame
  file += packet(false, 0, 4, socketcan(0x102, 2));
  EXPECT_EQ(error_of(file), "bad.pcapng: packet 2 at byte offset " + std::to_string(at) +
                                ": 5 bytes captured, fewer than SocketCAN's 8-byte header (--skip-bad counts and skips such packets)");
  CaptureReadOptions skip;
  skip.skip_bad_lines = true;
  const Capture c = parse_pcap_capture(file, "bad.pcapng", skip);
  EXPECT_EQ(c.bad_lines, 2u);
  ASSERT_EQ(c.bad_line_examples.size(), 2u);
  EXPECT_NE(c.bad_line_examples[1].find("packet 3 at byte offset"), std::string::npos);
  EXPECT_NE(c.bad_line_examples[1].find("payload length 9: more than a classic CAN frame's 8 bytes"), std::string::npos);
  ASSERT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.frames[1].id, 0x102u);
}

std::string classic_pcap(bool big_endian, std::uint32_t magic, std::uint32_t link_type,
                         const std::vector<std::pair<std::pair<std::uint32_t, std::uint32_t>, std::string>>& records) {
  Bytes b{big_endian};
  b.u32(magic).u16(2).u16(4).u32(0).u32(0).u32(262144).u32(link_type);
  for (const auto& [time, data] : records)
    b.u32(time.first).u32(time.second).u32(static_cast<std::uint32_t>(data.size())).u32(static_cast<std::uint32_t>(data.size())).raw(data);
  return b.s;
}

TEST(PcapReader, ClassicPcapInBothByteOrdersAtMicroAndNanoseconds) {
  for (const bool be : {false, true}) {
    const std::string micro = classic_pcap(be, 0xA1B2C3D4, 227, {{{1700000000, 250000}, socketcan(0x80000000 | 0x12345, 2)},
                                                                 {{1700000001, 0}, socketcan(0x7FF, 8)}});
    const Capture c = parse_pcap_capture(micro, "m.pcap");
    EXPECT_EQ(c.format, "pcap");
    ASSERT_EQ(c.frames.size(), 2u) << be;
    EXPECT_EQ(c.interfaces, (std::vector<std::string>{"if0"}));
    EXPECT_EQ(c.frames[0].time_ns, 1700000000250000000);
    EXPECT_EQ(c.frames[0].id, 0x12345u);
    EXPECT_TRUE(c.frames[0].extended);
    EXPECT_EQ(c.frames[1].time_ns, 1700000001000000000);
    const std::string nano = classic_pcap(be, 0xA1B23C4D, 227, {{{5, 123456789}, socketcan(0x10, 0)}});
    const Capture n = parse_pcap_capture(nano, "n.pcap");
    ASSERT_EQ(n.frames.size(), 1u);
    EXPECT_EQ(n.frames[0].time_ns, 5123456789);
  }
}

TEST(PcapReader, CutRecordsAndOtherLinkTypes) {
  const std::string file = classic_pcap(false, 0xA1B2C3D4, 227, {{{1, 0}, socketcan(0x10, 0)}});
  EXPECT_EQ(error_of(file.substr(0, 20)), "bad.pcapng: byte offset 0: a pcap file header is 24 bytes, the file has 20");
  EXPECT_EQ(error_of(file.substr(0, file.size() - 1)),
            "bad.pcapng: byte offset 24: record of 16 bytes runs past the end of the file (15 bytes left): the file is cut");
  const Capture ethernet = parse_pcap_capture(classic_pcap(false, 0xA1B2C3D4, 1, {{{1, 0}, std::string(60, 'x')}}), "e.pcap");
  EXPECT_EQ(ethernet.frames.size(), 0u);
  EXPECT_EQ(ethernet.other_packets, 1u);
}

}  // namespace
}  // namespace lauv::bridge::analysis
