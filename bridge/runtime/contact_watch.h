// Which contacts of a step are new: a pair of hulls (or a hull and the seabed) that touches
// now and did not touch at the end of the step before. One event per contact, not per step.
#pragma once

#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "world_simulation.h"

namespace lauv::bridge {

class ContactWatch {
 public:
  // The contacts of the step just done that started in it.
  std::vector<sim::WorldContact> started(const std::vector<sim::WorldContact>& contacts);
  std::uint64_t contacts_started() const { return contacts_started_; }

 private:
  std::set<std::pair<int, int>> touching_;  // pairs (or vehicle, kSeabed) in contact last step
  std::uint64_t contacts_started_ = 0;
};

}  // namespace lauv::bridge
