// frozen: a device's readings stuck at their values at activation. A serial twin samples
// the world as it was; a CAN sensor repeats its last frame exactly (its noise stops too),
// only its E2E counter goes on and the frame is sealed again.
#pragma once

#include <map>
#include <optional>

#include "e2e.h"
#include "kind_tools.h"

namespace lauv::bridge::kinds {

class FrozenEffect final : public FaultEffect {
 public:
  explicit FrozenEffect(const NoParams&) {}
  void on_activate(FaultEntry&, FaultEngine&, const FaultActivation& a) override { frozen_ = a.truth; }
  void on_deactivate(FaultEntry&, FaultEngine&) override {
    frozen_.reset();
    frozen_frames_.clear();
  }
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    const std::uint32_t id = pass.arrived.id;
    if (e.spec.target.device != engine.transmitter_device(id) || engine.is_heartbeat(id)) return FaultPass::kOn;
    can::CanFrame& f = pass.current.frame;
    const auto [stuck, first] = frozen_frames_.try_emplace(id, f);
    if (first) return FaultPass::kOn;
    const can::MessageDef* m = engine.dbc().find_message(id, pass.arrived.extended);
    const can::SignalDef* counter = m ? m->find_signal("Counter") : nullptr;
    const auto value = counter ? static_cast<std::uint8_t>(can::decode_raw(*counter, f.data.data())) : std::uint8_t{0};
    f.data = stuck->second.data;
    if (m != nullptr) can::seal(*m, f, value);
    ++e.frames_touched;
    engine.mark_can(e, f, true, "frozen");
    return FaultPass::kOn;
  }
  void sample(FaultEntry&, SampleView& s) override {
    if (!frozen_) return;
    s.view = *frozen_;
    s.view.time_s = s.truth.time_s;
    s.attitude_changed = false;  // the frozen state is consistent as it is
  }

 private:
  std::optional<sim::VehicleState> frozen_;
  std::map<std::uint32_t, can::CanFrame> frozen_frames_;  // CAN devices: the payload each message is stuck at
};

inline constexpr FaultKind kFrozenFault = fault_kind<NoParams, FrozenEffect>(
    "frozen", "the device's readings stuck at their values at activation", {.device = true}, /*samples=*/true);

}  // namespace lauv::bridge::kinds
