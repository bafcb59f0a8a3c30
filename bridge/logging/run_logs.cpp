#include "run_logs.h"

#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "log_text.h"
#include "time/clock.h"

namespace lauv::bridge {

std::string candump_time(double wall_time_s) {
  const auto seconds = static_cast<long long>(std::floor(wall_time_s));
  auto micros = static_cast<long long>(std::llround((wall_time_s - static_cast<double>(seconds)) * 1e6));
  long long whole = seconds;
  if (micros >= 1000000) {
    micros -= 1000000;
    ++whole;
  }
  return fmt::format("({}.{:06d})", whole, micros);
}

std::string candump_line(double wall_time_s, const std::string& iface, const can::CanFrame& frame) {
  std::string line = candump_time(wall_time_s) + " " + iface + " ";
  line += frame.extended ? fmt::format("{:08X}#", frame.id) : fmt::format("{:03X}#", frame.id);
  if (frame.remote) {
    line += 'R';
  } else {
    for (int i = 0; i < frame.len; ++i) line += fmt::format("{:02X}", frame.data[static_cast<size_t>(i)]);
  }
  line += '\n';
  return line;
}

RunLogs::RunLogs(const std::string& folder)
    : folder_(folder), can_(folder + "/can.log"), truth_(folder + "/truth.csv"), events_(folder + "/events.jsonl") {
  truth_.append_now(
      "t_sim_s,t_wall_s,x_m,y_m,depth_m,roll_deg,pitch_deg,heading_deg,u_m_s,v_m_s,w_m_s,p_rad_s,q_rad_s,r_rad_s,"
      "rpm,thrust_N,fin0_rad,fin1_rad,fin2_rad,fin3_rad\n");
}

void RunLogs::can_frame(double wall_time_s, const std::string& iface, const can::CanFrame& frame, bool received) {
  // Received frames are written at once: nothing the on-board side sent is lost on a crash.
  if (received) {
    can_.append_now(candump_line(wall_time_s, iface, frame));
  } else {
    can_.append(candump_line(wall_time_s, iface, frame));
  }
}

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
}

void RunLogs::flush() {
  can_.flush();
  truth_.flush();
  events_.flush();
}

}  // namespace lauv::bridge
