#include "logging/world_logs.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "angle_units.h"
#include "logging/log_text.h"

namespace lauv::bridge {

using sim::kDegPerRad;

WorldLogs::WorldLogs(const std::string& folder) : csv_(folder + "/world.csv"), events_(folder + "/world-events.jsonl") {
  csv_.append_now("t_sim_s,vehicle,x_m,y_m,depth_m,roll_deg,pitch_deg,heading_deg,u_m_s,v_m_s,w_m_s,seabed_contact,vehicle_contact\n");
}

void WorldLogs::vehicle_row(double t_s, const std::string& vehicle, const sim::VehicleState& s) {
  csv_.append(fmt::format("{:.3f},{},{:.3f},{:.3f},{:.4f},{:.3f},{:.3f},{:.3f},{:.4f},{:.4f},{:.4f},{},{}\n", t_s, vehicle,
                          s.position_ned_m.x(), s.position_ned_m.y(), s.position_ned_m.z(), s.euler.phi_rad * kDegPerRad,
                          s.euler.theta_rad * kDegPerRad, s.euler.psi_rad * kDegPerRad, s.nu(0), s.nu(1), s.nu(2),
                          s.seabed_contact ? 1 : 0, s.vehicle_contact ? 1 : 0));
}

void WorldLogs::contact(const ContactRecord& c) {
  events_.append_now(json_text(nlohmann::ordered_json{{"t_sim", c.t_s}, {"event", "contact"}, {"a", c.a}, {"b", c.b},
                                                      {"north_m", c.position_ned_m.x()}, {"east_m", c.position_ned_m.y()},
                                                      {"depth_m", c.position_ned_m.z()}, {"penetration_m", c.penetration_m}}) +
                     "\n");
}

void WorldLogs::modem_ping(const PingRecord& p) {
  events_.append_now(json_text(nlohmann::ordered_json{{"t_sim", p.t_arrival_s}, {"event", "modem_ping"}, {"from", p.from},
                                                      {"to", p.to}, {"source_address", p.source_address},
                                                      {"destination_address", p.destination_address}}) +
                     "\n");
}

void WorldLogs::flush() {
  csv_.flush();
  events_.flush();
}

void WorldLogs::sync() {
  csv_.sync();
  events_.sync();
}

}  // namespace lauv::bridge
