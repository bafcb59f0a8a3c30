// dropout: a device's data messages or replies stop; its heartbeats go on.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

class DropoutEffect final : public FaultEffect {
 public:
  explicit DropoutEffect(const NoParams&) {}
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    const auto& ids = e.spec.target.can_ids;
    const std::uint32_t id = pass.arrived.id;
    if (e.spec.target.device != engine.transmitter_device(id) || (!ids.empty() && std::find(ids.begin(), ids.end(), id) == ids.end()))
      return FaultPass::kOn;
    if (engine.is_heartbeat(id)) return FaultPass::kOn;
    ++e.frames_touched;
    engine.mark_can(e, pass.current.frame, true, "dropout");
    return FaultPass::kStop;
  }
  FaultPass serial_out(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override {
    if (e.spec.target.device != pass.device) return FaultPass::kOn;
    ++e.frames_touched;
    engine.mark_serial(e, pass.device, pass.chunk.bytes.data(), pass.chunk.bytes.size(), true, "dropout");
    return FaultPass::kStop;
  }
};

inline constexpr FaultKind kDropoutFault = fault_kind<NoParams, DropoutEffect>(
    "dropout", "a device's data messages or replies stop; heartbeats go on", {.device = true});

}  // namespace lauv::bridge::kinds
