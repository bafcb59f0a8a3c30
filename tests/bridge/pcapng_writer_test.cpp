// The pcapng writer (`run --pcap`): the blocks' bytes exactly (block lengths and their
// trailing copies, the byte-order magic, LINKTYPE_CAN_SOCKETCAN 227, if_tsresol, SocketCAN's
// big-endian ID with the EFF/RTR flags, epb_flags direction, the t_sim comment), and RunLogs
// writing the capture in can.log's order, frame for frame, through the log writer.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analysis/capture.h"
#include "lauv_version.h"
#include "logging/can_pcap_log.h"
#include "logging/pcapng_blocks.h"
#include "logging/run_logs.h"
#include "test_files.h"

namespace lauv::bridge {
namespace {

namespace fs = std::filesystem;

std::string hex(const std::string& bytes) {
  std::string out;
  for (const char c : bytes) out += fmt::format("{:02X}", static_cast<unsigned char>(c));
  return out;
}

std::uint32_t u32_le(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bytes.at(at + static_cast<std::size_t>(i)));
  return v;
}

can::CanFrame frame(std::uint32_t id, std::vector<std::uint8_t> data, bool extended = false, bool remote = false) {
  can::CanFrame f;
  f.id = id;
  f.extended = extended;
  f.remote = remote;
  f.len = static_cast<std::uint8_t>(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
  return f;
}

using lauv::test::read_file;

TEST(PcapngBlocks, SectionHeaderIsLittleEndianVersion1WithTheApplication) {
  std::string out;
  pcapng::append_section_header(out, "lauv-hil 9.9");
  // type, length 48, byte-order magic, 1.0, section length -1, shb_userappl (4) "lauv-hil 9.9"
  // (12 bytes, no padding), opt_endofopt, length again.
  EXPECT_EQ(hex(out),
            "0A0D0D0A" "30000000" "4D3C2B1A" "0100" "0000" "FFFFFFFFFFFFFFFF"
            "0400" "0C00" + hex("lauv-hil 9.9") + "00000000" "30000000");
  EXPECT_EQ(out.size(), 8u + 16u + 16u + 4u + 4u);
}

TEST(PcapngBlocks, InterfaceIsSocketCan227WithNameAndMicroseconds) {
  std::string out;
  pcapng::append_can_interface(out, "vcan0", pcapng::kMicrosecondResolution);
  // type 1, length 44, link type 227 (0x00E3), reserved, snap length 0, if_name "vcan0"
  // padded to 8, if_tsresol 6 padded to 4, opt_endofopt, length.
  EXPECT_EQ(hex(out), "01000000" "2C000000" "E300" "0000" "00000000" "0200" "0500" "7663616E30000000" "0900" "0100" "06000000"
                      "00000000" "2C000000");
}

TEST(PcapngBlocks, EnhancedPacketCarriesTheSocketCanFrameDirectionAndComment) {
  std::string out;
  const std::uint64_t stamp_us = 1700000001234567;  // 0x00060A24'18311687
  pcapng::append_can_packet(out, 0, stamp_us, frame(0x123, {0xDE, 0xAD, 0xBE}), pcapng::kDirectionInbound, "t_sim=1.5");
  // interface 0, timestamp high/low, captured 16, original 16, the frame (ID big-endian,
  // length 3, three zero bytes, data zero-padded to 8), epb_flags 1 (inbound), opt_comment
  // "t_sim=1.5" (9 bytes, padded to 12), opt_endofopt, length 76.
  EXPECT_EQ(hex(out), std::string("06000000" "4C000000" "00000000" "240A0600" "87163118" "10000000" "10000000")+
                          "00000123" "03000000" "DEADBE0000000000"
                          "0200" "0400" "01000000"
                          "0100" "0900" + hex("t_sim=1.5") + "000000"
                          "00000000" "4C000000");
  EXPECT_EQ(u32_le(out, 4), out.size());
  EXPECT_EQ(u32_le(out, out.size() - 4), out.size());
  EXPECT_EQ((std::uint64_t{u32_le(out, 12)} << 32) | u32_le(out, 16), stamp_us);
}

TEST(PcapngBlocks, ExtendedRemoteAndOutboundFlags) {
  std::string out;
  pcapng::append_socketcan_frame(out, frame(0x1F334455, {0xCA, 0xFE}, true));
  EXPECT_EQ(hex(out), "9F334455" "02000000" "CAFE000000000000");  // EFF flag 0x80000000
  out.clear();
  can::CanFrame remote = frame(0x7FF, {}, false, true);
  remote.len = 4;  // the requested length
  remote.data[0] = 0xAA;  // never written: a remote frame has no data
  pcapng::append_socketcan_frame(out, remote);
  EXPECT_EQ(hex(out), "400007FF" "04000000" "0000000000000000");  // RTR flag 0x40000000
  out.clear();
  pcapng::append_can_packet(out, 3, 0, frame(0x10, {}), pcapng::kDirectionOutbound, "");
  EXPECT_EQ(out.size(), 28u + 16u + 8u + 4u + 4u);  // no comment option
  EXPECT_EQ(u32_le(out, 8), 3u);                 // interface id
  EXPECT_EQ(hex(out.substr(44, 8)), "0200" "0400" "02000000");  // epb_flags: outbound
}

TEST(CanPcapLog, WritesTheHeaderThenAnInterfaceBeforeItsFirstPacket) {
  const std::string dir = ::testing::TempDir() + "/lauv-pcap-writer";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    LogWriter writer;
    CanPcapLog pcap(dir + "/a.pcapng", kCanLogReorderWindow_us, writer);
    pcap.frame(1700000000000100, 0.0001, "vcan0", frame(0x20, {1}), false);
    pcap.frame(1700000000000200, 0.0002, "vcan1", frame(0x21, {2}), true);
    pcap.frame(1700000000000050, 0.00005, "vcan1", frame(0x22, {3}), true);  // older: put in its place
    pcap.sync();
    EXPECT_EQ(pcap.packets(), 3u);
    EXPECT_EQ(pcap.interfaces(), (std::vector<std::string>{"vcan0", "vcan1"}));
  }
  const std::string bytes = read_file(dir + "/a.pcapng");
  std::string expected;
  pcapng::append_section_header(expected, version_line("lauv-hil"));
  pcapng::append_can_interface(expected, "vcan0", 6);
  pcapng::append_can_interface(expected, "vcan1", 6);
  pcapng::append_can_packet(expected, 1, 1700000000000050, frame(0x22, {3}), pcapng::kDirectionInbound, "t_sim=0.000050");
  pcapng::append_can_packet(expected, 0, 1700000000000100, frame(0x20, {1}), pcapng::kDirectionOutbound, "t_sim=0.000100");
  pcapng::append_can_packet(expected, 1, 1700000000000200, frame(0x21, {2}), pcapng::kDirectionInbound, "t_sim=0.000200");
  EXPECT_EQ(hex(bytes), hex(expected));
}

TEST(CanPcapLog, AnUnwritablePathIsAnErrorNamingIt) {
  try {
    CanPcapLog pcap("/nonexistent-folder/x.pcapng", kCanLogReorderWindow_us);
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write /nonexistent-folder/x.pcapng: No such file or directory");
  }
}

// Through RunLogs as the runner uses it: the capture holds can.log's frames in can.log's order
// (the same stamps, the same reorder window), read back by `lauv-hil jitter`'s reader.
TEST(RunLogsPcap, TheCaptureHoldsCanLogsFramesInItsOrder) {
  const std::string dir = ::testing::TempDir() + "/lauv-pcap-runlogs";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    RunLogs logs(dir);
    logs.open_pcap(dir + "/run.pcapng");
    for (int i = 0; i < 500; ++i) {
      const double t = 1700000001.0 + 0.001 * i;
      logs.can_frame(t, "vcan0", frame(0x100 + static_cast<std::uint32_t>(i % 7), {static_cast<std::uint8_t>(i)}), false, 0.001 * i);
      // A received frame reaches the log 42 ms after its kernel stamp, behind later sent ones.
      if (i % 10 == 0 && i >= 42)
        logs.can_frame(t - 0.042, "vcan0", frame(0x010, {0xEE, static_cast<std::uint8_t>(i)}), true, 0.001 * i - 0.042);
      if (i % 50 == 0) logs.flush();
    }
    logs.sync();
    ASSERT_NE(logs.pcap(), nullptr);
    EXPECT_EQ(logs.pcap()->packets(), 500u + 45u);
  }
  const auto from_log = analysis::read_capture_file(dir + "/can.log");
  const auto from_pcap = analysis::read_capture_file(dir + "/run.pcapng");
  EXPECT_EQ(from_pcap.format, "pcapng");
  EXPECT_EQ(from_pcap.interfaces, from_log.interfaces);
  ASSERT_EQ(from_pcap.frames.size(), from_log.frames.size());
  ASSERT_EQ(from_log.frames.size(), 545u);
  for (std::size_t i = 0; i < from_log.frames.size(); ++i) {
    const auto& a = from_log.frames[i];
    const auto& b = from_pcap.frames[i];
    EXPECT_EQ(a.time_ns, b.time_ns) << "frame " << i;
    EXPECT_EQ(a.id, b.id) << "frame " << i;
    EXPECT_EQ(a.data_length, b.data_length) << "frame " << i;
  }
}

}  // namespace
}  // namespace lauv::bridge
