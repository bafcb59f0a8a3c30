// The run's CAN frames as a pcapng capture (`lauv-hil run --pcap FILE`), for Wireshark,
// tshark and dumpcap users: the frames of can.log in can.log's order (the same stamps through
// the same reorder window), each an Enhanced Packet Block with LINKTYPE_CAN_SOCKETCAN, its
// direction (inbound: received from the bus, outbound: sent by the bridge), the wall-clock
// stamp of can.log (if_tsresol: microseconds) and a comment with the frame's virtual time,
// "t_sim=12.345678" (seconds). One Interface Description Block per CAN interface, written
// before its first frame. Written by the log writer thread like every run log (LogFile):
// flushed with can.log, nothing lost at a clean stop, a write failure or drop reported.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "can_frame.h"
#include "log_file.h"

namespace lauv::bridge {

class CanPcapLog {
 public:
  // Creates (truncates) the file and writes its section header; throws "cannot write PATH: why".
  CanPcapLog(const std::string& path, std::int64_t reorder_window_us, LogWriter& writer = default_log_writer());

  // stamp_us: can.log's stamp of the frame (can::candump_stamp_us); sim_time_s: its virtual time.
  void frame(std::int64_t stamp_us, double sim_time_s, const std::string& iface, const can::CanFrame& frame, bool received);
  void flush() { file_.flush(); }
  void sync() { file_.sync(); }

  const LogFile& file() const { return file_; }
  std::uint64_t packets() const { return packets_; }  // handed to the writer (not dropped)
  const std::vector<std::string>& interfaces() const { return interfaces_; }

 private:
  // The interface's index in the section, its IDB staged first; none if the IDB was dropped.
  bool find_interface(const std::string& iface, std::uint32_t& index);

  LogFile file_;
  std::vector<std::string> interfaces_;
  std::string block_;  // the loop's scratch for one block
  std::uint64_t packets_ = 0;
};

}  // namespace lauv::bridge
