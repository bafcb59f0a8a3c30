#include "analysis/pcap_capture.h"

#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "logging/pcapng_blocks.h"

namespace lauv::bridge::analysis {
namespace {

namespace png = pcapng;
// Tick arithmetic wider than 64 bits (a tick count times 10^9).
__extension__ typedef unsigned __int128 Uint128;
__extension__ typedef __int128 Int128;

constexpr std::uint32_t kPcapMagicMicroseconds = 0xA1B2C3D4;
constexpr std::uint32_t kPcapMagicNanoseconds = 0xA1B23C4D;
constexpr std::size_t kPcapFileHeaderBytes = 24;
constexpr std::size_t kPcapRecordHeaderBytes = 16;
constexpr std::size_t kBlockOverheadBytes = 12;  // type, length, trailing length
constexpr std::int64_t kMaxTimestampNs = kMaxTimestampSeconds * 1'000'000'000;

std::uint32_t load_u32(std::string_view bytes, std::size_t at, bool big_endian) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) {
    const auto b = static_cast<std::uint8_t>(bytes[at + static_cast<std::size_t>(big_endian ? i : 3 - i)]);
    v = (v << 8) | b;
  }
  return v;
}

std::uint16_t load_u16(std::string_view bytes, std::size_t at, bool big_endian) {
  const auto b0 = static_cast<std::uint8_t>(bytes[at]);
  const auto b1 = static_cast<std::uint8_t>(bytes[at + 1]);
  return static_cast<std::uint16_t>(big_endian ? (b0 << 8) | b1 : (b1 << 8) | b0);
}

// An interface's clock: ticks of 10^-exponent s (or 2^-exponent s), plus if_tsoffset seconds.
struct TimeUnit {
  bool binary = false;
  std::uint8_t exponent = 6;
  std::int64_t offset_s = 0;
};

// Ticks to nanoseconds since the epoch; false when out of the capture's range.
bool ticks_to_ns(std::uint64_t ticks, const TimeUnit& unit, std::int64_t& time_ns) {
  Uint128 ns = 0;
  if (unit.binary) {
    if (unit.exponent >= 64) return false;  // no capture clock ticks that finely
    ns = (static_cast<Uint128>(ticks) * 1'000'000'000u) >> unit.exponent;
  } else if (unit.exponent <= 9) {
    Uint128 scale = 1;
    for (int i = unit.exponent; i < 9; ++i) scale *= 10;
    ns = static_cast<Uint128>(ticks) * scale;
  } else {
    ns = ticks;
    for (int i = 9; i < unit.exponent && ns > 0; ++i) ns /= 10;
  }
  const Int128 total = static_cast<Int128>(ns) + static_cast<Int128>(unit.offset_s) * 1'000'000'000;
  if (total < 0 || total > kMaxTimestampNs) return false;
  time_ns = static_cast<std::int64_t>(total);
  return true;
}

struct Interface {
  std::string name;
  std::uint16_t link_type = 0;
  TimeUnit unit;
};

class PcapReader {
 public:
  PcapReader(std::string_view bytes, const std::string& source, const CaptureReadOptions& options, Capture& capture)
      : bytes_(bytes), source_(source), options_(options), capture_(capture) {}

  void read_pcapng();
  void read_pcap();

 private:
  [[noreturn]] void malformed(std::size_t offset, const std::string& why) const {
    throw CaptureError(fmt::format("{}: byte offset {}: {}", source_, offset, why));
  }
  void bad_packet(std::size_t offset, const std::string& why);
  void packet(std::size_t offset, const Interface& interface, std::uint64_t ticks, std::string_view data);
  void interface_description(std::size_t offset, std::size_t body, std::size_t body_end);

  std::string_view bytes_;
  const std::string& source_;
  const CaptureReadOptions& options_;
  Capture& capture_;
  bool big_endian_ = false;
  std::vector<Interface> interfaces_;  // the current section's, by interface id
};

void PcapReader::bad_packet(std::size_t offset, const std::string& why) {
  const std::string message = fmt::format("{}: packet {} at byte offset {}: {}", source_, capture_.lines, offset, why);
  if (!options_.skip_bad_lines) throw CaptureError(message + " (--skip-bad counts and skips such packets)");
  ++capture_.bad_lines;
  if (capture_.bad_line_examples.size() < options_.bad_line_examples) capture_.bad_line_examples.push_back(message);
}

// One packet: a SocketCAN frame on a CAN interface becomes a CaptureFrame.
void PcapReader::packet(std::size_t offset, const Interface& interface, std::uint64_t ticks, std::string_view data) {
  ++capture_.lines;
  if (interface.link_type != png::kLinkTypeCanSocketCan) {
    ++capture_.other_packets;
    return;
  }
  if (data.size() < png::kSocketCanHeaderBytes)
    return bad_packet(offset, fmt::format("{} bytes captured, fewer than SocketCAN's {}-byte header", data.size(),
                                          png::kSocketCanHeaderBytes));
  const std::uint32_t id_and_flags = load_u32(data, 0, true);  // network byte order
  if (id_and_flags & png::kCanErrFlag) {
    ++capture_.other_packets;  // an error frame: the controller's state, no message
    return;
  }
  const auto length = static_cast<std::uint8_t>(data[4]);
  const bool extended = (id_and_flags & png::kCanEffFlag) != 0;
  const bool remote = (id_and_flags & png::kCanRtrFlag) != 0;
  const std::uint32_t id = id_and_flags & png::kCanIdMask;
  if (length > 8) return bad_packet(offset, fmt::format("payload length {}: more than a classic CAN frame's 8 bytes", length));
  if (!remote && data.size() < png::kSocketCanHeaderBytes + length)
    return bad_packet(offset, fmt::format("payload length {} but {} data bytes captured", length,
                                          data.size() - png::kSocketCanHeaderBytes));
  if (!extended && id > 0x7FF) return bad_packet(offset, fmt::format("11-bit ID 0x{:X} over 0x7FF", id));
  std::int64_t time_ns = 0;
  if (!ticks_to_ns(ticks, interface.unit, time_ns))
    return bad_packet(offset, fmt::format("timestamp out of range (0 to {} s)", kMaxTimestampSeconds));
  CaptureFrame frame;
  frame.time_ns = time_ns;
  frame.id = id;
  frame.extended = extended;
  frame.remote = remote;
  frame.data_length = remote ? 0 : length;
  frame.interface_index = capture_interface_index(capture_, interface.name);
  capture_.frames.push_back(frame);
  if (options_.keep_payloads) {
    std::array<std::uint8_t, 8> payload{};
    for (std::size_t i = 0; i < frame.data_length; ++i)
      payload[i] = static_cast<std::uint8_t>(data[png::kSocketCanHeaderBytes + i]);
    capture_.payloads.push_back(payload);
  }
}

void PcapReader::interface_description(std::size_t offset, std::size_t body, std::size_t body_end) {
  if (body_end - body < 8) malformed(offset, "Interface Description Block shorter than its 8 fixed bytes");
  Interface interface;
  interface.link_type = load_u16(bytes_, body, big_endian_);
  interface.name = fmt::format("if{}", interfaces_.size());
  // Options: code, length, value padded to 32 bits, up to opt_endofopt or the body's end.
  std::size_t at = body + 8;
  while (at + 4 <= body_end) {
    const std::uint16_t code = load_u16(bytes_, at, big_endian_);
    const std::uint16_t length = load_u16(bytes_, at + 2, big_endian_);
    if (code == png::kOptionEnd) break;
    const std::size_t value = at + 4;
    if (value + length > body_end) malformed(at, fmt::format("option {} of {} bytes runs past its block", code, length));
    const std::string_view text = bytes_.substr(value, length);
    if (code == png::kIfName && length > 0) {
      interface.name.assign(text.substr(0, text.find('\0')));
    } else if (code == png::kIfTimestampResolution && length >= 1) {
      const auto resolution = static_cast<std::uint8_t>(text[0]);
      interface.unit.binary = (resolution & 0x80u) != 0;
      interface.unit.exponent = resolution & 0x7Fu;
    } else if (code == png::kIfTimestampOffset && length >= 8) {
      const std::uint64_t high = load_u32(bytes_, value + (big_endian_ ? 0 : 4), big_endian_);
      const std::uint64_t low = load_u32(bytes_, value + (big_endian_ ? 4 : 0), big_endian_);
      interface.unit.offset_s = static_cast<std::int64_t>((high << 32) | low);
    }
    at = value + ((length + 3u) & ~std::size_t{3});
  }
  interfaces_.push_back(std::move(interface));
}

void PcapReader::read_pcapng() {
  std::size_t offset = 0;
  bool in_section = false;
  while (offset < bytes_.size()) {
    if (bytes_.size() - offset < kBlockOverheadBytes)
      malformed(offset, fmt::format("{} bytes left, fewer than a block's {}: the file is cut", bytes_.size() - offset,
                                    kBlockOverheadBytes));
    const bool section_header = load_u32(bytes_, offset, false) == png::kSectionHeaderBlock;  // the same either way
    if (section_header) {
      const std::uint32_t magic = load_u32(bytes_, offset + 8, false);
      if (magic == png::kByteOrderMagic) {
        big_endian_ = false;
      } else if (load_u32(bytes_, offset + 8, true) == png::kByteOrderMagic) {
        big_endian_ = true;
      } else {
        malformed(offset + 8, fmt::format("Section Header Block with byte-order magic 0x{:08X}, not 0x1A2B3C4D", magic));
      }
      in_section = true;
      interfaces_.clear();  // interface ids are per section
    } else if (!in_section) {
      malformed(offset, "not a pcapng file: the first block is not a Section Header Block");
    }
    const std::uint32_t type = load_u32(bytes_, offset, big_endian_);
    const std::uint32_t length = load_u32(bytes_, offset + 4, big_endian_);
    if (length < kBlockOverheadBytes || length % 4 != 0)
      malformed(offset, fmt::format("block type 0x{:08X} has length {} (at least 12, a multiple of 4)", type, length));
    if (length > bytes_.size() - offset)
      malformed(offset, fmt::format("block type 0x{:08X} of {} bytes runs past the end of the file ({} bytes left): the file is cut",
                                    type, length, bytes_.size() - offset));
    const std::uint32_t trailing = load_u32(bytes_, offset + length - 4, big_endian_);
    if (trailing != length)
      malformed(offset, fmt::format("block type 0x{:08X}: its length {} and its trailing copy {} differ", type, length, trailing));
    const std::size_t body = offset + 8;
    const std::size_t body_end = offset + length - 4;
    const std::size_t body_bytes = body_end - body;
    if (section_header) {
      if (body_bytes < 16) malformed(offset, "Section Header Block shorter than its 16 fixed bytes");
      const std::uint16_t major = load_u16(bytes_, body + 4, big_endian_);
      if (major != 1) malformed(offset, fmt::format("pcapng version {}.{} (this reader knows 1.x)", major,
                                                    load_u16(bytes_, body + 6, big_endian_)));
    } else if (type == png::kInterfaceDescriptionBlock) {
      interface_description(offset, body, body_end);
    } else if (type == png::kEnhancedPacketBlock || type == png::kPacketBlockObsolete) {
      const bool enhanced = type == png::kEnhancedPacketBlock;
      if (body_bytes < 20) malformed(offset, fmt::format("{} shorter than its 20 fixed bytes", enhanced ? "Enhanced Packet Block" : "Packet Block"));
      const std::uint32_t interface_id = enhanced ? load_u32(bytes_, body, big_endian_) : load_u16(bytes_, body, big_endian_);
      const std::uint64_t ticks = (std::uint64_t{load_u32(bytes_, body + 4, big_endian_)} << 32) | load_u32(bytes_, body + 8, big_endian_);
      const std::uint32_t captured = load_u32(bytes_, body + 12, big_endian_);
      if (captured > body_bytes - 20)
        malformed(offset, fmt::format("packet of {} bytes captured in a block with room for {}", captured, body_bytes - 20));
      if (interface_id >= interfaces_.size())
        malformed(offset, fmt::format("packet on interface {}, but the section describes {} interface(s)", interface_id,
                                      interfaces_.size()));
      packet(offset, interfaces_[interface_id], ticks, bytes_.substr(body + 20, captured));
    } else if (type == png::kSimplePacketBlock) {
      ++capture_.lines;
      bad_packet(offset, "a Simple Packet Block carries no timestamp");
    }
    // Every other block (name resolution, statistics, decryption secrets, custom): not frames.
    offset += length;
  }
}

void PcapReader::read_pcap() {
  if (bytes_.size() < kPcapFileHeaderBytes)
    malformed(0, fmt::format("a pcap file header is {} bytes, the file has {}", kPcapFileHeaderBytes, bytes_.size()));
  const std::uint32_t magic_le = load_u32(bytes_, 0, false);
  big_endian_ = !(magic_le == kPcapMagicMicroseconds || magic_le == kPcapMagicNanoseconds);
  const std::uint32_t magic = load_u32(bytes_, 0, big_endian_);
  Interface interface;
  interface.name = "if0";
  interface.unit.exponent = magic == kPcapMagicNanoseconds ? 9 : 6;
  interface.link_type = static_cast<std::uint16_t>(load_u32(bytes_, 20, big_endian_) & 0xFFFFu);  // upper bits: FCS
  const std::uint32_t fraction_limit = magic == kPcapMagicNanoseconds ? 1'000'000'000u : 1'000'000u;
  std::size_t offset = kPcapFileHeaderBytes;
  while (offset < bytes_.size()) {
    if (bytes_.size() - offset < kPcapRecordHeaderBytes)
      malformed(offset, fmt::format("{} bytes left, fewer than a record header's {}: the file is cut", bytes_.size() - offset,
                                    kPcapRecordHeaderBytes));
    const std::uint32_t seconds = load_u32(bytes_, offset, big_endian_);
    const std::uint32_t fraction = load_u32(bytes_, offset + 4, big_endian_);
    const std::uint32_t captured = load_u32(bytes_, offset + 8, big_endian_);
    if (captured > bytes_.size() - offset - kPcapRecordHeaderBytes)
      malformed(offset, fmt::format("record of {} bytes runs past the end of the file ({} bytes left): the file is cut", captured,
                                    bytes_.size() - offset - kPcapRecordHeaderBytes));
    const std::string_view data = bytes_.substr(offset + kPcapRecordHeaderBytes, captured);
    if (fraction >= fraction_limit) {
      ++capture_.lines;
      bad_packet(offset, fmt::format("fraction of a second {} (at most {})", fraction, fraction_limit - 1));
    } else {
      packet(offset, interface, std::uint64_t{seconds} * fraction_limit + fraction, data);
    }
    offset += kPcapRecordHeaderBytes + captured;
  }
}

}  // namespace

CaptureFormat capture_format_of(std::string_view first_bytes) {
  if (first_bytes.size() < 4) return CaptureFormat::kCandump;
  const std::uint32_t le = load_u32(first_bytes, 0, false);
  const std::uint32_t be = load_u32(first_bytes, 0, true);
  if (le == png::kSectionHeaderBlock) return CaptureFormat::kPcapng;
  for (const std::uint32_t magic : {kPcapMagicMicroseconds, kPcapMagicNanoseconds})
    if (le == magic || be == magic) return CaptureFormat::kPcap;
  return CaptureFormat::kCandump;
}

const char* to_string(CaptureFormat format) {
  switch (format) {
    case CaptureFormat::kPcap: return "pcap";
    case CaptureFormat::kPcapng: return "pcapng";
    case CaptureFormat::kCandump: break;
  }
  return "candump";
}

Capture parse_pcap_capture(std::string_view bytes, const std::string& source_name, const CaptureReadOptions& options) {
  Capture capture;
  capture.source = source_name;
  const CaptureFormat format = capture_format_of(bytes);
  capture.format = to_string(format);
  capture.frames.reserve(bytes.size() / 48);  // an EPB of a CAN frame: 48-64 bytes
  PcapReader reader(bytes, capture.source, options, capture);
  if (format == CaptureFormat::kPcapng) {
    reader.read_pcapng();
  } else if (format == CaptureFormat::kPcap) {
    reader.read_pcap();
  } else {
    throw CaptureError(fmt::format("{}: not a pcap or pcapng file (its first bytes are no pcap magic)", source_name));
  }
  return capture;
}

}  // namespace lauv::bridge::analysis
