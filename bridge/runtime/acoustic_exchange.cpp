#include "runtime/acoustic_exchange.h"

#include <optional>

#include "logging/world_logs.h"
#include "runtime/vehicle_runner.h"

namespace lauv::bridge {

void AcousticExchange::exchange(const std::vector<std::unique_ptr<VehicleRunner>>& vehicles) {
  std::vector<std::optional<shim::AcousticPeer>> identities;
  for (const auto& v : vehicles) identities.push_back(v->acoustic_identity());
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    std::vector<shim::AcousticPeer> peers;
    for (std::size_t j = 0; j < vehicles.size(); ++j)
      if (j != i && identities[j]) peers.push_back(*identities[j]);
    vehicles[i]->set_acoustic_peers(std::move(peers));
  }
  for (const auto& v : vehicles) {
    for (auto* node : v->acoustic_nodes()) {
      for (const auto& ping : node->take_pings_delivered()) {
        ++pings_delivered_;
        for (const auto& target : vehicles) {
          if (target->name() != ping.vehicle) continue;
          for (auto* heard : target->acoustic_nodes()) heard->hear_ping(ping.source_address, ping.destination_address, ping.t_arrival_s);
          if (world_logs_ != nullptr)
            world_logs_->modem_ping(
                PingRecord{ping.t_arrival_s, v->name(), ping.vehicle, ping.source_address, ping.destination_address});
        }
      }
    }
  }
}

}  // namespace lauv::bridge
