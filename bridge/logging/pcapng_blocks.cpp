#include "pcapng_blocks.h"

#include <algorithm>

namespace lauv::bridge::pcapng {
namespace {

void put_u16_le(std::string& out, std::uint16_t v) {
  out += static_cast<char>(v & 0xFFu);
  out += static_cast<char>(v >> 8);
}

void put_u32_le(std::string& out, std::uint32_t v) {
  for (int shift = 0; shift < 32; shift += 8) out += static_cast<char>((v >> shift) & 0xFFu);
}

void put_u32_be(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((v >> shift) & 0xFFu);
}

void pad_to_32_bits(std::string& out, std::size_t begin) {
  while ((out.size() - begin) % 4 != 0) out += '\0';
}

// An option's value is at most 65535 bytes (its length is 16 bits): longer text is cut.
void put_option(std::string& out, std::uint16_t code, std::string_view value) {
  value = value.substr(0, 0xFFFF);
  put_u16_le(out, code);
  put_u16_le(out, static_cast<std::uint16_t>(value.size()));
  const std::size_t begin = out.size();
  out.append(value);
  pad_to_32_bits(out, begin);
}

void put_end_of_options(std::string& out) {
  put_u16_le(out, kOptionEnd);
  put_u16_le(out, 0);
}

// Opens a block (type and a length filled in by end_block); returns where it starts.
std::size_t begin_block(std::string& out, std::uint32_t type) {
  const std::size_t begin = out.size();
  put_u32_le(out, type);
  put_u32_le(out, 0);
  return begin;
}

// The trailing copy of the total length, and the leading one patched in.
void end_block(std::string& out, std::size_t begin) {
  const auto total = static_cast<std::uint32_t>(out.size() - begin + 4);
  put_u32_le(out, total);
  for (int i = 0; i < 4; ++i) out[begin + 4 + static_cast<std::size_t>(i)] = static_cast<char>((total >> (8 * i)) & 0xFFu);
}

}  // namespace

void append_section_header(std::string& out, std::string_view user_application) {
  const std::size_t begin = begin_block(out, kSectionHeaderBlock);
  put_u32_le(out, kByteOrderMagic);
  put_u16_le(out, 1);  // major version
  put_u16_le(out, 0);  // minor version
  put_u32_le(out, 0xFFFFFFFFu);  // section length: -1, not given (the file grows while written)
  put_u32_le(out, 0xFFFFFFFFu);
  put_option(out, kShbUserApplication, user_application);
  put_end_of_options(out);
  end_block(out, begin);
}

void append_can_interface(std::string& out, std::string_view interface_name, std::uint8_t resolution_digits) {
  const std::size_t begin = begin_block(out, kInterfaceDescriptionBlock);
  put_u16_le(out, kLinkTypeCanSocketCan);
  put_u16_le(out, 0);  // reserved
  put_u32_le(out, 0);  // snap length: none
  put_option(out, kIfName, interface_name);
  const char resolution = static_cast<char>(resolution_digits);
  put_option(out, kIfTimestampResolution, std::string_view(&resolution, 1));
  put_end_of_options(out);
  end_block(out, begin);
}

void append_socketcan_frame(std::string& out, const can::CanFrame& frame) {
  std::uint32_t id = frame.id & (frame.extended || frame.error ? kCanIdMask : 0x7FFu);
  if (frame.error) id |= kCanErrFlag;  // the classes in the ID, as SocketCAN hands it up
  else if (frame.extended) id |= kCanEffFlag;
  if (frame.remote) id |= kCanRtrFlag;
  put_u32_be(out, id);
  const std::uint8_t len = std::min<std::uint8_t>(frame.len, 8);
  out += static_cast<char>(len);  // a remote frame: the requested length, as SocketCAN's can_dlc
  out.append(3, '\0');           // padding, reserved, reserved (CAN FD flags: none)
  for (std::size_t i = 0; i < 8; ++i) out += static_cast<char>(!frame.remote && i < len ? frame.data[i] : 0);
}

void append_can_packet(std::string& out, std::uint32_t interface_id, std::uint64_t timestamp, const can::CanFrame& frame,
                       std::uint32_t direction, std::string_view comment) {
  const std::size_t begin = begin_block(out, kEnhancedPacketBlock);
  put_u32_le(out, interface_id);
  put_u32_le(out, static_cast<std::uint32_t>(timestamp >> 32));
  put_u32_le(out, static_cast<std::uint32_t>(timestamp & 0xFFFFFFFFu));
  put_u32_le(out, kSocketCanFrameBytes);  // captured
  put_u32_le(out, kSocketCanFrameBytes);  // on the wire
  append_socketcan_frame(out, frame);     // 16 bytes: already 32-bit aligned
  put_u16_le(out, kEpbFlags);
  put_u16_le(out, 4);
  put_u32_le(out, direction);
  if (!comment.empty()) put_option(out, kOptionComment, comment);
  put_end_of_options(out);
  end_block(out, begin);
}

}  // namespace lauv::bridge::pcapng
