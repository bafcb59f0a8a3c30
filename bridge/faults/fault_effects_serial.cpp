// Faults on serial links: the unit is one chunk (what the twin wrote at once: one reply,
// one sentence; or what the driver's write delivered).
#include <algorithm>

#include "devices/device_registry.h"
#include "fault_engine.h"

namespace lauv::bridge {

bool FaultEngine::matches_serial(const Entry& e, const std::string& device, bool to_onboard) const {
  if (e.state != FaultState::kActive || !is_link_fault(e.spec.kind)) return false;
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

namespace {
void flip_bits(sim::Random& random, std::vector<std::uint8_t>& bytes, int bits) {
  if (bytes.empty()) return;
  for (int i = 0; i < bits; ++i) {
    const auto bit = static_cast<std::size_t>(random.uniform() * static_cast<double>(8 * bytes.size()));
    bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
}
}  // namespace

void FaultEngine::serial_out(const std::string& device, const std::uint8_t* data, std::size_t n, double t_s,
                             std::vector<ByteChunk>& out) {
  ByteChunk chunk{std::vector<std::uint8_t>(data, data + n), t_s};
  if (active_count_ == 0) {
    out.push_back(std::move(chunk));
    return;
  }
  std::vector<ByteChunk> extra;
  for (auto& e : entries_) {
    if (e.state != FaultState::kActive) continue;
    const FaultKind k = e.spec.kind;
    if ((k == FaultKind::kSilence || k == FaultKind::kDropout) && e.spec.target.device == device) {
      ++e.frames_touched;
      mark_serial(e, device, chunk.bytes.data(), chunk.bytes.size(), true, k == FaultKind::kSilence ? "silenced" : "dropout");
      return;
    }
    if (!matches_serial(e, device, true)) continue;
    switch (k) {
      case FaultKind::kDrop:
        if (hits(e)) {
          ++e.frames_touched;
          mark_serial(e, device, chunk.bytes.data(), chunk.bytes.size(), true, "dropped");
          return;
        }
        break;
      case FaultKind::kDelay:
        chunk.t_s += e.spec.params.delay_s + e.spec.params.jitter_s * e.random.uniform();
        ++e.frames_touched;
        mark_serial(e, device, chunk.bytes.data(), chunk.bytes.size(), true, "delayed");
        break;
      case FaultKind::kDuplicate:
        if (hits(e)) {
          ++e.frames_touched;
          for (int i = 0; i < e.spec.params.copies; ++i) extra.push_back(chunk);
          mark_serial(e, device, chunk.bytes.data(), chunk.bytes.size(), true, "duplicated");
        }
        break;
      case FaultKind::kCorrupt:
        if (hits(e)) {
          const auto& p = e.spec.params;
          if (p.corrupt_mode == "truncate" || p.corrupt_mode == "dlc") {
            const std::size_t keep = p.keep_bytes >= 0 ? static_cast<std::size_t>(p.keep_bytes) : chunk.bytes.size() / 2;
            chunk.bytes.resize(std::min(keep, chunk.bytes.size()));
          } else {
            flip_bits(e.random, chunk.bytes, p.bits);
          }
          ++e.frames_touched;
          mark_serial(e, device, chunk.bytes.data(), chunk.bytes.size(), true,
                      p.corrupt_mode == "truncate" ? "truncated" : "corrupted");
        }
        break;
      case FaultKind::kBaudMismatch:
        // A receiver at the wrong speed samples the wrong bits: every byte comes out garbage.
        for (auto& b : chunk.bytes) b = static_cast<std::uint8_t>(e.random.next_u64());
        ++e.frames_touched;
        mark_serial(e, device, chunk.bytes.data(), chunk.bytes.size(), true, "garbled");
        break;
      default: break;
    }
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
  for (auto& e : entries_) {
    if (!matches_serial(e, device, false)) continue;
    switch (e.spec.kind) {
      case FaultKind::kDrop:
        if (hits(e)) {
          ++e.frames_touched;
          mark_serial(e, device, chunk.bytes.data(), chunk.bytes.size(), false, "dropped");
          return;
        }
        break;
      case FaultKind::kDelay:
        chunk.t_s += e.spec.params.delay_s + e.spec.params.jitter_s * e.random.uniform();
        ++e.frames_touched;
        mark_serial(e, device, chunk.bytes.data(), chunk.bytes.size(), false, "delayed");
        break;
      case FaultKind::kCorrupt:
        if (hits(e)) {
          if (e.spec.params.corrupt_mode == "truncate") {
            chunk.bytes.resize(std::min(chunk.bytes.size(), e.spec.params.keep_bytes >= 0
                                                                 ? static_cast<std::size_t>(e.spec.params.keep_bytes)
                                                                 : chunk.bytes.size() / 2));
          } else {
            flip_bits(e.random, chunk.bytes, e.spec.params.bits);
          }
          ++e.frames_touched;
          mark_serial(e, device, chunk.bytes.data(), chunk.bytes.size(), false, "corrupted");
        }
        break;
      case FaultKind::kBaudMismatch:
        for (auto& b : chunk.bytes) b = static_cast<std::uint8_t>(e.random.next_u64());
        ++e.frames_touched;
        mark_serial(e, device, chunk.bytes.data(), chunk.bytes.size(), false, "garbled");
        break;
      default: break;
    }
  }
  out.push_back(std::move(chunk));
}

void FaultEngine::serial_injections(const std::string& device, double t0_s, double t1_s, bool to_onboard,
                                    std::vector<ByteChunk>& out) {
  if (active_count_ == 0) return;
  for (auto& e : entries_) {
    const FaultKind k = e.spec.kind;
    if ((k != FaultKind::kInject && k != FaultKind::kFlood && k != FaultKind::kGarbage) || !matches_serial(e, device, to_onboard))
      continue;
    if ((k == FaultKind::kInject || k == FaultKind::kFlood) && e.spec.params.bytes.empty()) continue;
    const auto& p = e.spec.params;
    auto make = [&](double t) {
      ByteChunk c{p.bytes, t};
      if (k == FaultKind::kGarbage) {
        c.bytes.resize(1 + static_cast<std::size_t>(e.random.uniform() * 16));
        for (auto& b : c.bytes) b = static_cast<std::uint8_t>(e.random.next_u64());
      }
      ++e.frames_touched;
      mark_serial(e, device, c.bytes.data(), c.bytes.size(), to_onboard, k == FaultKind::kGarbage ? "garbage" : "injected");
      out.push_back(std::move(c));
    };
    if (k == FaultKind::kInject && p.rate_hz <= 0.0) {
      if (!e.emitted_once) {
        make(t0_s);
        e.emitted_once = true;
        if (!e.spec.duration_s) {
          deactivate(e, t0_s, "done");
          finish_or_rearm(e, t0_s);
        }
      }
      continue;
    }
    const double end_s = e.spec.duration_s ? std::min(t1_s, e.on_s + *e.spec.duration_s) : t1_s;  // none at the window's end
    for (double t = e.on_s + static_cast<double>(e.emitted) / p.rate_hz; t < end_s - 1e-9;
         t = e.on_s + static_cast<double>(++e.emitted) / p.rate_hz)
      make(std::max(t, t0_s));
  }
}

}  // namespace lauv::bridge
