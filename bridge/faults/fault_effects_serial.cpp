// Byte chunks on serial links through the faults: the unit is one chunk (what the twin
// wrote at once: one reply, one sentence; or what the driver's write delivered).
#include "devices/device_registry.h"
#include "fault_engine.h"

namespace lauv::bridge {

bool FaultEngine::matches_serial(const Entry& e, const std::string& device, bool to_onboard) const {
  if (e.state != FaultState::kActive) return false;
  const auto& t = e.spec.target;
  if (!t.link.empty() && t.link != device) return false;
  if (!t.device.empty() && t.device != device) return false;
  if (t.link.empty() && t.device.empty()) return false;  // CAN-only targets (id/message)
  if (!t.can_ids.empty()) return false;
  if (t.direction == FaultDirection::kToOnboard && !to_onboard) return false;
  if (t.direction == FaultDirection::kFromOnboard && to_onboard) return false;
  return true;
}

void FaultEngine::mark_serial(const Entry& e, const std::string& device, const std::uint8_t* data, std::size_t n,
                              bool to_onboard, const char* action) {
  // "serial:<key>" (serial:keller, serial:umodem), as the line's log file serial-<key>.log.
  const DeviceEntry* entry = find_device(device);
  marks_.serial(wall_now_s_, t_now_s_, entry != nullptr ? entry->key : device, data, n, to_onboard, action, e.id, e.spec.name);
}

void FaultEngine::serial_out(const std::string& device, const std::uint8_t* data, std::size_t n, double t_s,
                             std::vector<ByteChunk>& out) {
  ByteChunk chunk{std::vector<std::uint8_t>(data, data + n), t_s};
  if (active_count_ == 0) {
    out.push_back(std::move(chunk));
    return;
  }
  std::vector<ByteChunk> extra;
  SerialPass pass{device, chunk, extra};
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive) continue;
    if (e.effect->serial_out(e, *this, pass) == FaultPass::kStop) return;
  }
  out.push_back(std::move(chunk));
  for (auto& x : extra) out.push_back(std::move(x));
}

void FaultEngine::serial_in(const std::string& device, const std::uint8_t* data, std::size_t n, double t_s,
                            std::vector<ByteChunk>& out) {
  ByteChunk chunk{std::vector<std::uint8_t>(data, data + n), t_s};
  if (active_count_ == 0) {
    out.push_back(std::move(chunk));
    return;
  }
  std::vector<ByteChunk> extra;
  SerialPass pass{device, chunk, extra};
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive) continue;
    if (e.effect->serial_in(e, *this, pass) == FaultPass::kStop) return;
  }
  out.push_back(std::move(chunk));
}

void FaultEngine::serial_injections(const std::string& device, double t0_s, double t1_s, bool to_onboard,
                                    std::vector<ByteChunk>& out) {
  if (active_count_ == 0) return;
  for (auto& e : entries_)
    if (e.state == FaultState::kActive) e.effect->serial_injections(e, *this, device, t0_s, t1_s, to_onboard, out);
}

}  // namespace lauv::bridge
