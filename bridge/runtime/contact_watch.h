// Which contacts of a step are new: a pair of hulls (or a hull and the seabed) that touches
// now and did not touch at the end of the step before. One event per contact, not per step.
#pragma once

#include <cstdint>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "logging/world_logs.h"
#include "runtime/vehicle_runner.h"
#include "world_simulation.h"

namespace lauv::bridge {

class ContactWatch {
 public:
  // The contacts of the step just done that started in it.
  std::vector<sim::WorldContact> started(const std::vector<sim::WorldContact>& contacts);
  // The same, each started contact as an event of both vehicles (body indices are the
  // vehicles' order) and a line of world-events.jsonl (world_logs: null in a world of one).
  void report(const std::vector<sim::WorldContact>& contacts, double t_s, const std::vector<std::unique_ptr<VehicleRunner>>& vehicles,
              WorldLogs* world_logs);
  std::uint64_t contacts_started() const { return contacts_started_; }

 private:
  std::set<std::pair<int, int>> touching_;  // pairs (or vehicle, kSeabed) in contact last step
  std::uint64_t contacts_started_ = 0;
};

}  // namespace lauv::bridge
