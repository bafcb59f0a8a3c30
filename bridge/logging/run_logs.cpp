#include "run_logs.h"

#include <cmath>
#include <iterator>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "log_text.h"
#include "time/clock.h"

namespace lauv::bridge {

namespace {

// "(SECONDS.MICROS) IFACE ID#DATA" without the newline, appended to line: hex by table, no
// fmt call per byte (the loop formats every frame it logs).
void append_candump(std::int64_t stamp_us, const std::string& iface, const can::CanFrame& frame, std::string& line) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  const std::int64_t seconds = stamp_us >= 0 ? stamp_us / 1000000 : -((-stamp_us + 999999) / 1000000);
  const std::int64_t micros = stamp_us - seconds * 1000000;
  fmt::format_to(std::back_inserter(line), "({}.{:06d}) ", seconds, micros);
  line += iface;
  line += ' ';
  const int id_digits = frame.extended ? 8 : 3;
  for (int shift = 4 * (id_digits - 1); shift >= 0; shift -= 4) line += kHex[(frame.id >> shift) & 0xFu];
  line += '#';
  if (frame.remote) {
    line += 'R';
    return;
  }
  for (int i = 0; i < frame.len; ++i) {
    const std::uint8_t b = frame.data[static_cast<std::size_t>(i)];
    line += kHex[b >> 4];
    line += kHex[b & 0xFu];
  }
}

}  // namespace

std::int64_t candump_stamp_us(double wall_time_s) {
  const auto seconds = static_cast<long long>(std::floor(wall_time_s));
  const auto micros = static_cast<long long>(std::llround((wall_time_s - static_cast<double>(seconds)) * 1e6));
  return static_cast<std::int64_t>(seconds) * 1000000 + micros;
}

std::string candump_time(double wall_time_s) {
  const std::int64_t stamp_us = candump_stamp_us(wall_time_s);
  const std::int64_t seconds = stamp_us >= 0 ? stamp_us / 1000000 : -((-stamp_us + 999999) / 1000000);
  return fmt::format("({}.{:06d})", seconds, stamp_us - seconds * 1000000);
}

std::string candump_line(double wall_time_s, const std::string& iface, const can::CanFrame& frame) {
  std::string line;
  append_candump(candump_stamp_us(wall_time_s), iface, frame, line);
  line += '\n';
  return line;
}

void can_log_line(std::int64_t stamp_us, const std::string& iface, const can::CanFrame& frame, bool received, std::string& line) {
  line.clear();
  append_candump(stamp_us, iface, frame, line);
  line += received ? " R\n" : " T\n";
}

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
  const std::int64_t stamp_us = candump_stamp_us(wall_time_s);
  can_log_line(stamp_us, iface, frame, received, line_);
  can_.append_stamped(stamp_us, line_);
  if (pcap_) pcap_->frame(stamp_us, sim_time_s, iface, frame, received);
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
