// The pcapng blocks a CAN capture needs (the IETF draft "PCAP Next Generation Dump File
// Format", draft-ietf-opsawg-pcapng): a Section Header Block, one Interface Description Block
// per CAN interface with LINKTYPE_CAN_SOCKETCAN (227), and an Enhanced Packet Block per frame
// carrying its direction (epb_flags) and a comment. Written little-endian (the byte-order
// magic says so; readers take either). The packet is what SocketCAN hands to a raw socket:
// the CAN ID with its EFF/RTR/ERR flags big-endian, the payload length, three bytes of
// padding/reserved and the 8 data bytes (zeros past the length): 16 bytes, as Wireshark's
// own SocketCAN captures are (tcpdump.org's LINKTYPE_CAN_SOCKETCAN page).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "can_frame.h"

namespace lauv::bridge::pcapng {

inline constexpr std::uint32_t kSectionHeaderBlock = 0x0A0D0D0A;
inline constexpr std::uint32_t kInterfaceDescriptionBlock = 0x00000001;
inline constexpr std::uint32_t kPacketBlockObsolete = 0x00000002;
inline constexpr std::uint32_t kSimplePacketBlock = 0x00000003;
inline constexpr std::uint32_t kEnhancedPacketBlock = 0x00000006;
inline constexpr std::uint32_t kByteOrderMagic = 0x1A2B3C4D;

inline constexpr std::uint16_t kOptionEnd = 0;
inline constexpr std::uint16_t kOptionComment = 1;
inline constexpr std::uint16_t kShbUserApplication = 4;
inline constexpr std::uint16_t kIfName = 2;
inline constexpr std::uint16_t kIfTimestampResolution = 9;
inline constexpr std::uint16_t kIfTimestampOffset = 14;
inline constexpr std::uint16_t kEpbFlags = 2;

// epb_flags bits 0-1.
inline constexpr std::uint32_t kDirectionInbound = 1;
inline constexpr std::uint32_t kDirectionOutbound = 2;

inline constexpr std::uint16_t kLinkTypeCanSocketCan = 227;
inline constexpr std::uint32_t kCanEffFlag = 0x80000000u;
inline constexpr std::uint32_t kCanRtrFlag = 0x40000000u;
inline constexpr std::uint32_t kCanErrFlag = 0x20000000u;
inline constexpr std::uint32_t kCanIdMask = 0x1FFFFFFFu;
inline constexpr std::size_t kSocketCanHeaderBytes = 8;
inline constexpr std::size_t kSocketCanFrameBytes = 16;  // header + 8 data bytes

// The run's timestamps are whole microseconds (can.log's): if_tsresol 6 (10^-6 s).
inline constexpr std::uint8_t kMicrosecondResolution = 6;

// The Section Header Block: byte-order magic, version 1.0, section length unknown (-1), and
// shb_userappl naming the program.
void append_section_header(std::string& out, std::string_view user_application);
// An Interface Description Block: LINKTYPE_CAN_SOCKETCAN, no snap length limit, if_name, and
// if_tsresol = 10^-resolution_digits s.
void append_can_interface(std::string& out, std::string_view interface_name, std::uint8_t resolution_digits);
// SocketCAN's 16 bytes of a classic frame (see above).
void append_socketcan_frame(std::string& out, const can::CanFrame& frame);
// An Enhanced Packet Block of one CAN frame on interface_id (the IDBs' order in the section),
// timestamp in the interface's units, epb_flags = direction, and opt_comment (none if empty).
void append_can_packet(std::string& out, std::uint32_t interface_id, std::uint64_t timestamp, const can::CanFrame& frame,
                       std::uint32_t direction, std::string_view comment);

}  // namespace lauv::bridge::pcapng
