#include "run_logs.h"

#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "candump.h"
#include "log_text.h"
#include "time/clock.h"

namespace lauv::bridge {

RunLogs::RunLogs(const std::string& folder)
    : folder_(folder),
      can_(folder + "/can.log", kCanLogReorderWindow_us),
      truth_(folder + "/truth.csv"),
      events_(folder + "/events.jsonl") {
  can_.rotate_at(traffic_log_rotation());
  truth_.append_now(
      "t_sim_s,t_wall_s,x_m,y_m,depth_m,roll_deg,pitch_deg,heading_deg,u_m_s,v_m_s,w_m_s,p_rad_s,q_rad_s,r_rad_s,"
      "rpm,thrust_N,fin0_rad,fin1_rad,fin2_rad,fin3_rad\n");
}

void RunLogs::can_frame(double wall_time_s, const std::string& iface, const can::CanFrame& frame, bool received,
                        double sim_time_s) {
  // Staged; the runner hands the lines over after every receive batch and every wake.
  const std::int64_t stamp_us = can::candump_stamp_us(wall_time_s);
  line_.clear();
  can::append_candump_line(stamp_us, iface, frame, received ? 'R' : 'T', line_);
  line_ += '\n';
  can_.append_stamped(stamp_us, line_);
  if (pcap_) pcap_->frame(stamp_us, sim_time_s, iface, frame, received);
  if (tap_ != nullptr) tap_->can_frame(wall_time_s, frame, received, sim_time_s);
}

void RunLogs::open_pcap(const std::string& path) { pcap_ = std::make_unique<CanPcapLog>(path, kCanLogReorderWindow_us); }

void RunLogs::truth(double sim_time_s, double wall_time_s, const sim::VehicleState& s, const sim::ActuatorState& a) {
  constexpr double deg = 180.0 / std::numbers::pi;
  auto fin = [&](size_t i) { return i < a.fin_angles_rad.size() ? a.fin_angles_rad[i] : 0.0; };
  truth_.append(fmt::format("{:.3f},{:.6f},{:.3f},{:.3f},{:.4f},{:.3f},{:.3f},{:.3f},{:.4f},{:.4f},{:.4f},{:.5f},{:.5f},{:.5f},"
                            "{:.1f},{:.3f},{:.5f},{:.5f},{:.5f},{:.5f}\n",
                            sim_time_s, wall_time_s, s.position_ned_m.x(), s.position_ned_m.y(), s.position_ned_m.z(),
                            s.euler.phi_rad * deg, s.euler.theta_rad * deg, s.euler.psi_rad * deg, s.nu(0), s.nu(1), s.nu(2),
                            s.nu(3), s.nu(4), s.nu(5), a.propeller_rpm, s.thrust_N, fin(0), fin(1), fin(2), fin(3)));
}

void RunLogs::event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) {
  // The detail often quotes what a driver sent: any byte may be in it.
  const double t_wall = wall_clock_ ? wall_clock_(t_s) : Clock::realtime_now_s();
  nlohmann::ordered_json j{{"t_sim", t_s}, {"t_wall", t_wall}, {"device", log_text(device)}, {"event", log_text(kind)}};
  if (!detail.empty()) j["detail"] = log_text(detail);
  events_.append_now(json_text(j) + "\n");
  if (tap_ != nullptr) tap_->event(t_s, device, kind, detail);
}

void RunLogs::flush() {
  can_.flush();
  truth_.flush();
  events_.flush();
  if (pcap_) pcap_->flush();
}

void RunLogs::sync() {
  truth_.flush();
  events_.flush();
  if (pcap_) pcap_->sync();
  can_.sync();  // the writer is shared: waits for the others too
}

}  // namespace lauv::bridge
