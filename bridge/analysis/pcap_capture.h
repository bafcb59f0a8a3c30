// CAN captures in libpcap's formats, for `lauv-hil jitter`: pcapng (Wireshark, dumpcap,
// `lauv-hil run --pcap`) and classic pcap (tcpdump; microsecond and nanosecond magic, either
// byte order), of LINKTYPE_CAN_SOCKETCAN (227) interfaces. Told from a candump log by their
// first four bytes. Each packet becomes a CaptureFrame (its interface: the IDB's if_name, or
// "ifN"; its time: the interface's if_tsresol and if_tsoffset, to integer nanoseconds).
//
// A malformed block or file header (a length that runs past the file or disagrees with its
// trailing copy, a bad byte-order magic, a truncated option) stops the read: the CaptureError
// names the file and the block's byte offset. A well-formed block whose packet is not a CAN
// frame (shorter than SocketCAN's 8-byte header, a payload length over 8) is a bad packet
// (skipped and counted with --skip-bad, like a candump log's bad line). Error frames (the ERR
// flag) and packets of interfaces of another link type are not data frames: skipped and
// counted (Capture::other_packets).
#pragma once

#include <string>
#include <string_view>

#include "analysis/capture.h"

namespace lauv::bridge::analysis {

enum class CaptureFormat { kCandump, kPcap, kPcapng };
// From the file's first bytes (fewer than 4: a candump log).
CaptureFormat capture_format_of(std::string_view first_bytes);
const char* to_string(CaptureFormat format);

Capture parse_pcap_capture(std::string_view bytes, const std::string& source_name, const CaptureReadOptions& options = {});

}  // namespace lauv::bridge::analysis
