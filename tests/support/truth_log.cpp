#include "truth_log.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace lauv::test {

namespace {
constexpr const char* kHeader =
    "t_sim_s,t_wall_s,x_m,y_m,depth_m,roll_deg,pitch_deg,heading_deg,u_m_s,v_m_s,w_m_s,p_rad_s,q_rad_s,r_rad_s,"
    "rpm,thrust_N,fin0_rad,fin1_rad,fin2_rad,fin3_rad";
constexpr std::size_t kColumns = 20;
}  // namespace

TruthLog TruthLog::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  if (!std::getline(in, line) || line != kHeader) throw std::runtime_error(path + ": not a truth.csv header: " + line);
  TruthLog log;
  while (std::getline(in, line)) {
    double v[kColumns];
    std::size_t n = 0;
    const char* p = line.c_str();
    while (n < kColumns && *p != '\0') {
      char* end = nullptr;
      v[n++] = std::strtod(p, &end);
      if (end == p) break;
      p = *end == ',' ? end + 1 : end;
    }
    if (n != kColumns) continue;  // a line cut by the bridge's stop
    TruthRow r;
    r.t_sim_s = v[0], r.t_wall_s = v[1], r.x_m = v[2], r.y_m = v[3], r.depth_m = v[4];
    r.roll_deg = v[5], r.pitch_deg = v[6], r.heading_deg = v[7];
    r.u_m_s = v[8], r.v_m_s = v[9], r.w_m_s = v[10], r.p_rad_s = v[11], r.q_rad_s = v[12], r.r_rad_s = v[13];
    r.rpm = v[14], r.thrust_N = v[15];
    for (std::size_t i = 0; i < 4; ++i) r.fin_rad[i] = v[16 + i];
    log.rows_.push_back(r);
  }
  return log;
}

namespace {
template <class Key>
const TruthRow& nearest(const std::vector<TruthRow>& rows, double t, Key key) {
  if (rows.empty()) throw std::runtime_error("truth log is empty");
  const auto it = std::lower_bound(rows.begin(), rows.end(), t, [&](const TruthRow& r, double x) { return key(r) < x; });
  if (it == rows.begin()) return *it;
  if (it == rows.end()) return rows.back();
  return (key(*it) - t) < (t - key(*(it - 1))) ? *it : *(it - 1);
}
}  // namespace

const TruthRow& TruthLog::nearest_wall(double t_wall_s) const {
  return nearest(rows_, t_wall_s, [](const TruthRow& r) { return r.t_wall_s; });
}

const TruthRow& TruthLog::nearest_sim(double t_sim_s) const {
  return nearest(rows_, t_sim_s, [](const TruthRow& r) { return r.t_sim_s; });
}

std::span<const TruthRow> TruthLog::between_wall(double t0_wall_s, double t1_wall_s) const {
  const auto lo = std::lower_bound(rows_.begin(), rows_.end(), t0_wall_s,
                                   [](const TruthRow& r, double x) { return r.t_wall_s < x; });
  const auto hi = std::upper_bound(lo, rows_.end(), t1_wall_s, [](double x, const TruthRow& r) { return x < r.t_wall_s; });
  return {lo, hi};
}

}  // namespace lauv::test
