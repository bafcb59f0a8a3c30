#include "can_pcap_log.h"

#include <algorithm>
#include <iterator>

#include <fmt/format.h>

#include "lauv_version.h"
#include "pcapng_blocks.h"

namespace lauv::bridge {

CanPcapLog::CanPcapLog(const std::string& path, std::int64_t reorder_window_us, LogWriter& writer)
    : file_(path, reorder_window_us, writer) {
  pcapng::append_section_header(block_, version_line("lauv-hil"));
  file_.append_ahead(block_);
  file_.flush();
}

bool CanPcapLog::find_interface(const std::string& iface, std::uint32_t& index) {
  const auto known = std::find(interfaces_.begin(), interfaces_.end(), iface);
  if (known != interfaces_.end()) {
    index = static_cast<std::uint32_t>(known - interfaces_.begin());
    return true;
  }
  // Ahead of the held frames: in the file before any packet that names it.
  block_.clear();
  pcapng::append_can_interface(block_, iface, pcapng::kMicrosecondResolution);
  if (!file_.append_ahead(block_)) return false;  // dropped (counted): tried again at the next frame
  index = static_cast<std::uint32_t>(interfaces_.size());
  interfaces_.push_back(iface);
  return true;
}

void CanPcapLog::frame(std::int64_t stamp_us, double sim_time_s, const std::string& iface, const can::CanFrame& frame,
                       bool received) {
  std::uint32_t interface_id = 0;
  if (!find_interface(iface, interface_id)) return;
  char comment[48];
  const auto written = fmt::format_to_n(comment, sizeof comment, "t_sim={:.6f}", sim_time_s);
  block_.clear();
  pcapng::append_can_packet(block_, interface_id, static_cast<std::uint64_t>(std::max<std::int64_t>(stamp_us, 0)), frame,
                            received ? pcapng::kDirectionInbound : pcapng::kDirectionOutbound,
                            std::string_view(comment, std::min(written.size, sizeof comment)));
  const std::uint64_t dropped_before = file_.lines_dropped();
  file_.append_stamped(stamp_us, block_);
  if (file_.lines_dropped() == dropped_before) ++packets_;
}

}  // namespace lauv::bridge
