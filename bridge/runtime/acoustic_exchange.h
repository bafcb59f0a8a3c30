// The sea between the vehicles of a world: after each step every vehicle learns where the
// others' acoustic nodes are (the peers its modem's wavefronts of the next step travel to),
// and the pings that reached a vehicle are handed to its nodes and written to world-events.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace lauv::bridge {

class VehicleRunner;
class WorldLogs;

class AcousticExchange {
 public:
  // world_logs: where the pings go (nullptr: nowhere).
  explicit AcousticExchange(WorldLogs* world_logs) : world_logs_(world_logs) {}
  void exchange(const std::vector<std::unique_ptr<VehicleRunner>>& vehicles);
  std::uint64_t pings_delivered() const { return pings_delivered_; }

 private:
  WorldLogs* world_logs_;
  std::uint64_t pings_delivered_ = 0;
};

}  // namespace lauv::bridge
