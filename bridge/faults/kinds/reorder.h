// reorder: hold a matching CAN frame and send it after the next one, so the pair arrives swapped.
#pragma once

#include <optional>

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct ReorderParams final : FaultParams {
  double probability = 1.0;
  void declare(ParamSchema& s) override { s.number("probability", &probability, 0.0, 1.0, "", "per frame"); }
};

class ReorderEffect final : public FaultEffect {
 public:
  explicit ReorderEffect(const ReorderParams& p) : p_(p) {}
  void on_deactivate(FaultEntry&, FaultEngine& engine) override {
    // A frame held for reordering goes out now rather than never.
    if (held_) engine.release(*held_);
    held_.reset();
  }
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    if (!engine.matches_can(e, pass.current.frame, true)) return FaultPass::kOn;
    if (held_) {
      FaultedFrame earlier = *held_;
      held_.reset();
      earlier.t_s = pass.current.t_s;
      ++e.frames_touched;
      pass.out.push_back(pass.current);
      for (const auto& x : pass.extra) pass.out.push_back(x);
      pass.out.push_back(earlier);  // after the later frame: the pair arrives swapped
      return FaultPass::kStop;
    }
    if (!engine.hits(e, p_.probability)) return FaultPass::kOn;
    held_ = pass.current;
    held_->fault_id = e.id;
    held_->action = "reordered";
    return FaultPass::kStop;
  }

 private:
  const ReorderParams& p_;
  std::optional<FaultedFrame> held_;
};

inline constexpr FaultKind kReorderFault =
    fault_kind<ReorderParams, ReorderEffect>("reorder", "swap a matching frame with the next one", {.link_or_device = true});

}  // namespace lauv::bridge::kinds
