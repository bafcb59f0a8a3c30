// silence: a device sends nothing at all (CAN frames or serial replies).
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

class SilenceEffect final : public FaultEffect {
 public:
  explicit SilenceEffect(const NoParams&) {}
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    const auto& ids = e.spec.target.can_ids;
    const std::uint32_t id = pass.arrived.id;
    if (e.spec.target.device != engine.transmitter_device(id) || (!ids.empty() && std::find(ids.begin(), ids.end(), id) == ids.end()))
      return FaultPass::kOn;
    ++e.frames_touched;
    engine.mark_can(e, pass.current.frame, true, "silenced");
    return FaultPass::kStop;
  }
  FaultPass serial_out(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override {
    if (e.spec.target.device != pass.device) return FaultPass::kOn;
    ++e.frames_touched;
    engine.mark_serial(e, pass.device, pass.chunk.bytes.data(), pass.chunk.bytes.size(), true, "silenced");
    return FaultPass::kStop;
  }
};

inline constexpr FaultKind kSilenceFault =
    fault_kind<NoParams, SilenceEffect>("silence", "a device sends nothing at all", {.link_or_device = true, .device = true});

}  // namespace lauv::bridge::kinds
