// gps_no_fix: the receiver's antenna under water as far as it knows: no satellites,
// exactly the no-fix output.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

class GpsNoFixEffect final : public FaultEffect {
 public:
  explicit GpsNoFixEffect(const NoParams&) {}
  void sample(FaultEntry&, SampleView& s) override { s.view.position_ned_m.z() = std::max(s.view.position_ned_m.z(), 100.0); }
};

inline constexpr FaultKind kGpsNoFixFault =
    fault_kind<NoParams, GpsNoFixEffect>("gps_no_fix", "the GPS receiver loses its fix", {.device = true}, /*samples=*/true);

}  // namespace lauv::bridge::kinds
