// baud_mismatch: every byte garbled, as a receiver at the wrong speed samples the wrong bits.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct BaudMismatchParams final : FaultParams {
  int baud = 0;  // the speed the far end believes in
  void declare(ParamSchema& s) override { s.integer("baud", &baud, 50, 4000000, "the speed the far end believes in"); }
  std::optional<FaultProblem> missing(const std::set<std::string>&) const override {
    if (baud > 0) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.baud", "baud_mismatch needs baud"};
  }
};

class BaudMismatchEffect final : public FaultEffect {
 public:
  explicit BaudMismatchEffect(const BaudMismatchParams&) {}
  FaultPass serial_out(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override { return garble(e, engine, pass, true); }
  FaultPass serial_in(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override { return garble(e, engine, pass, false); }

 private:
  FaultPass garble(FaultEntry& e, FaultEngine& engine, SerialPass& pass, bool to_onboard) {
    if (!engine.matches_serial(e, pass.device, to_onboard)) return FaultPass::kOn;
    for (auto& b : pass.chunk.bytes) b = static_cast<std::uint8_t>(e.random.next_u64());
    ++e.frames_touched;
    engine.mark_serial(e, pass.device, pass.chunk.bytes.data(), pass.chunk.bytes.size(), to_onboard, "garbled");
    return FaultPass::kOn;
  }
};

inline constexpr FaultKind kBaudMismatchFault = fault_kind<BaudMismatchParams, BaudMismatchEffect>(
    "baud_mismatch", "every byte garbled as read at another baud rate", {.link_or_device = true, .serial_link = true});

}  // namespace lauv::bridge::kinds
