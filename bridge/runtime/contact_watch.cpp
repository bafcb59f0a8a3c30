#include "runtime/contact_watch.h"

#include <fmt/format.h>

namespace lauv::bridge {

std::vector<sim::WorldContact> ContactWatch::started(const std::vector<sim::WorldContact>& contacts) {
  std::vector<sim::WorldContact> started;
  std::set<std::pair<int, int>> now_touching;
  for (const auto& c : contacts) {
    const std::pair<int, int> pair{c.body_a, c.body_b};
    now_touching.insert(pair);
    if (touching_.count(pair) != 0) continue;
    ++contacts_started_;
    started.push_back(c);
  }
  touching_ = std::move(now_touching);
  return started;
}

void ContactWatch::report(const std::vector<sim::WorldContact>& contacts, double t_s,
                          const std::vector<std::unique_ptr<VehicleRunner>>& vehicles, WorldLogs* world_logs) {
  for (const auto& c : started(contacts)) {
    VehicleRunner& a = *vehicles.at(static_cast<std::size_t>(c.body_a));
    const bool seabed = c.body_b == sim::WorldContact::kSeabed;
    const std::string other = seabed ? "the seabed" : vehicles.at(static_cast<std::size_t>(c.body_b))->name();
    const std::string where = fmt::format("at [{:.2f}, {:.2f}, {:.2f}] m, penetration {:.4f} m", c.position_ned_m.x(),
                                          c.position_ned_m.y(), c.position_ned_m.z(), c.penetration_m);
    a.logs().event(t_s, "bridge", "contact", fmt::format("with {} {}", other, where));
    if (!seabed)
      vehicles.at(static_cast<std::size_t>(c.body_b))->logs().event(t_s, "bridge", "contact", fmt::format("with {} {}", a.name(), where));
    if (world_logs != nullptr)
      world_logs->contact(ContactRecord{t_s, a.name(), seabed ? std::string("seabed") : other, c.position_ned_m, c.penetration_m});
  }
}

}  // namespace lauv::bridge
