// bus_error: a matching frame's transmission attempt fails on the modelled bus (can.bus_timing
// classic) with a bit, stuff or CRC error: the error frame and the retransmission take bus
// time, the sending node's TEC rises by 8 and every other node's REC by 1, and enough errors
// make the node error-passive, then bus-off (bus/can_bus_model.h). Each attempt is judged on its
// own, so a retransmission may fail again.
#pragma once

#include "can_error_frame.h"
#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct BusErrorParams final : FaultParams {
  can::BusErrorType type = can::BusErrorType::kCrc;
  double probability = 1.0;
  int every_nth = 0;  // instead of a probability
  void declare(ParamSchema& s) override {
    s.choice("type", {"bit", "stuff", "crc"}, [this](size_t i) { type = static_cast<can::BusErrorType>(i); },
             "bit: the sender reads back another bit; stuff: six equal bits; crc: the receivers' CRC differs")
        .number("probability", &probability, 0.0, 1.0, "", "per transmission attempt")
        .integer("every_nth", &every_nth, 1, 1000000, "every Nth matching attempt instead");
  }
  bool needs_can_bus() const override { return true; }
  std::optional<std::string> refusal(const FaultSpec&, const FaultRunInfo& run, const std::string&) const override {
    if (run.can_bus_model) return std::nullopt;
    return std::string("bus errors need the bus model, and this run's CAN timing is ideal (can.bus_timing: classic, or "
                       "auto on a virtual interface)");
  }
};

class BusErrorEffect final : public FaultEffect {
 public:
  explicit BusErrorEffect(const BusErrorParams& p) : p_(p) {}
  std::optional<can::BusErrorType> can_bus_error(FaultEntry& e, FaultEngine& engine, const can::CanFrame& frame) override {
    if (!engine.matches_can(e, frame, true) || !engine.hits(e, p_.probability, p_.every_nth)) return std::nullopt;
    ++e.frames_touched;
    engine.mark_can(e, frame, true, p_.type == can::BusErrorType::kBit     ? "bit_error"
                                    : p_.type == can::BusErrorType::kStuff ? "stuff_error"
                                                                           : "crc_error");
    return p_.type;
  }

 private:
  const BusErrorParams& p_;
};

inline constexpr FaultKind kBusErrorFault = fault_kind<BusErrorParams, BusErrorEffect>(
    "bus_error", "matching frames fail on the modelled bus (bit/stuff/CRC error): error frames, retransmissions, counters",
    {.link_or_device = true});

}  // namespace lauv::bridge::kinds
