// The table of fault kinds: a new kind is its file in kinds/ and one row here.
#include "fault_kind_table.h"

#include <fmt/format.h>

#include "kinds/baud_mismatch.h"
#include "kinds/bias.h"
#include "kinds/bus_error.h"
#include "kinds/bus_off.h"
#include "kinds/corrupt.h"
#include "kinds/counter.h"
#include "kinds/current.h"
#include "kinds/delay.h"
#include "kinds/drift.h"
#include "kinds/drop.h"
#include "kinds/dropout.h"
#include "kinds/duplicate.h"
#include "kinds/error_reply.h"
#include "kinds/fin_slow.h"
#include "kinds/fin_stuck.h"
#include "kinds/flood.h"
#include "kinds/frozen.h"
#include "kinds/garbage.h"
#include "kinds/gps_no_fix.h"
#include "kinds/inject.h"
#include "kinds/leak.h"
#include "kinds/noise.h"
#include "kinds/reboot.h"
#include "kinds/reorder.h"
#include "kinds/signal.h"
#include "kinds/silence.h"
#include "kinds/spikes.h"
#include "kinds/thrust_loss.h"
#include "kinds/thruster_dead.h"
#include "kinds/thruster_reversed.h"

namespace lauv::bridge {

const std::vector<const FaultKind*>& fault_kinds() {
  using namespace kinds;
  static const std::vector<const FaultKind*> table{
      // On a link (CAN frames or serial bytes), filtered by target.
      &kDropFault, &kDelayFault, &kDuplicateFault, &kReorderFault, &kCorruptFault, &kInjectFault, &kFloodFault, &kSilenceFault,
      &kBusOffFault, &kBusErrorFault, &kGarbageFault, &kBaudMismatchFault, &kSignalFault, &kCounterFault,
      // In a device twin: what it samples or how it answers.
      &kFrozenFault, &kBiasFault, &kDriftFault, &kNoiseFault, &kSpikesFault, &kDropoutFault, &kRebootFault, &kErrorReplyFault,
      &kGpsNoFixFault,
      // In the physics.
      &kFinStuckFault, &kFinSlowFault, &kThrustLossFault, &kThrusterDeadFault, &kThrusterReversedFault, &kLeakFault,
      &kCurrentFault,
  };
  return table;
}

const FaultKind* find_fault_kind(const std::string& name) {
  for (const FaultKind* k : fault_kinds())
    if (name == k->name) return k;
  return nullptr;
}

std::vector<std::string> FaultKind::param_keys() const {
  const auto params = make_params();
  ParamSchema schema(ParamRules::kScenario);
  params->declare(schema);
  return schema.keys();
}

std::string describe_fault_kinds() {
  std::string out;
  for (const FaultKind* k : fault_kinds()) {
    std::string params;
    for (const auto& p : k->param_keys()) params += (params.empty() ? "" : ", ") + p;
    out += fmt::format("  {:<18} {}{}\n", k->name, k->summary, params.empty() ? "" : " [" + params + "]");
  }
  return out;
}

}  // namespace lauv::bridge
