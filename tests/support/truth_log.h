// The bridge's truth.csv (100 Hz, both clocks) read back for end-to-end checks: what the
// vehicle really did, to compare each device reply with the truth row nearest its receive
// time (t_wall, CLOCK_REALTIME) or with the envelope of the rows around it.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace lauv::test {

// One row, in the file's columns and units.
struct TruthRow {
  double t_sim_s = 0, t_wall_s = 0;
  double x_m = 0, y_m = 0, depth_m = 0;  // CB position, NED (depth = down)
  double roll_deg = 0, pitch_deg = 0, heading_deg = 0;
  double u_m_s = 0, v_m_s = 0, w_m_s = 0;
  double p_rad_s = 0, q_rad_s = 0, r_rad_s = 0;
  double rpm = 0, thrust_N = 0;
  std::array<double, 4> fin_rad{};  // actual fin angles (DUNE's sign), servo order
};

class TruthLog {
 public:
  // Throws std::runtime_error when the file is missing or its header is not truth.csv's.
  static TruthLog load(const std::string& path);

  const std::vector<TruthRow>& rows() const { return rows_; }
  bool empty() const { return rows_.empty(); }
  // The row whose t_wall is nearest to t_wall_s (rows must not be empty).
  const TruthRow& nearest_wall(double t_wall_s) const;
  const TruthRow& nearest_sim(double t_sim_s) const;
  // Rows with t_wall in [t0, t1] (empty span if none).
  std::span<const TruthRow> between_wall(double t0_wall_s, double t1_wall_s) const;

 private:
  std::vector<TruthRow> rows_;
};

}  // namespace lauv::test
