#include "sim_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <numbers>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "actuation.h"
#include "angle_units.h"
#include "commands/cli_checks.h"
#include "config/data_paths.h"
#include "config/simulation_config.h"
#include "physics_world.h"
#include "runtime/exit_status.h"
#include "vehicle_simulation.h"

namespace lauv::bridge {

namespace {
using sim::kDegPerRad;
// Bounds of the command line's inputs: well past the LAUV's own limits (fins stop at their
// max_angle, the motor at max_rpm), within what the physics integrates.
constexpr double kMaxFinCommand_rad = std::numbers::pi / 2;
constexpr double kMaxThrust_N = 500.0;  // ~25x the LAUV thruster; a minute at full fins tested
constexpr double kMaxRpm = 1e5;
constexpr double kMinDepth_m = -100.0, kMaxDepth_m = 11000.0;
constexpr double kMaxDuration_s = 1e6;

// A change of one actuation input at a time: "T:VALUE".
struct ScheduledValue {
  double time_s;
  double value;
};

struct SimOptions {
  std::string config;  // empty: the shipped config/lauv.yaml (data_paths.h)
  std::vector<std::string> overrides;
  double duration_s = 60.0;
  double delta_s_rad = 0.0;
  double delta_r_rad = 0.0;
  std::optional<double> thrust_N;
  std::optional<double> rpm;
  std::optional<double> depth_m;
  double roll_deg = 0.0;
  std::vector<std::string> delta_s_after;
  std::vector<std::string> delta_r_after;
  bool json = false;
  std::string csv;
};

std::vector<ScheduledValue> parse_schedule(const std::vector<std::string>& specs, const char* option) {
  std::vector<ScheduledValue> out;
  for (const auto& s : specs) {
    ScheduledValue v{};
    char extra = 0;
    if (std::sscanf(s.c_str(), "%lf:%lf%c", &v.time_s, &v.value, &extra) != 2 || !std::isfinite(v.time_s) ||
        !std::isfinite(v.value) || v.time_s < 0 || v.time_s > kMaxDuration_s || std::abs(v.value) > kMaxFinCommand_rad)
      throw CLI::ValidationError(option, fmt::format("expected T:RAD with T in [0, {}] s and RAD a finite angle in "
                                                     "[-{:.4f}, {:.4f}], got '{}'",
                                                     kMaxDuration_s, kMaxFinCommand_rad, kMaxFinCommand_rad, s));
    out.push_back(v);
  }
  std::sort(out.begin(), out.end(), [](auto& a, auto& b) { return a.time_s < b.time_s; });
  return out;
}

double scheduled(double initial, const std::vector<ScheduledValue>& schedule, double t) {
  double v = initial;
  for (const auto& s : schedule)
    if (t >= s.time_s) v = s.value;
  return v;
}

nlohmann::ordered_json state_json(const sim::VehicleState& s) {
  const double yaw_rate = euler_rate_matrix(s.euler).row(2).dot(s.nu.tail<3>());
  const double speed = std::hypot(s.velocity_over_ground_ned_m_s.x(), s.velocity_over_ground_ned_m_s.y());
  nlohmann::ordered_json j{{"t", s.time_s},
                   {"u", s.nu(0)},
                   {"v", s.nu(1)},
                   {"w", s.nu(2)},
                   {"p", s.nu(3)},
                   {"q", s.nu(4)},
                   {"r", s.nu(5)},
                   {"x", s.position_ned_m.x()},
                   {"y", s.position_ned_m.y()},
                   {"z", s.position_ned_m.z()},
                   {"phi_deg", s.euler.phi_rad * kDegPerRad},
                   {"theta_deg", s.euler.theta_rad * kDegPerRad},
                   {"psi_deg", s.euler.psi_rad * kDegPerRad},
                   {"thrust_N", s.thrust_N},
                   {"horizontal_speed_m_s", speed},
                   {"yaw_rate_deg_s", yaw_rate * kDegPerRad}};
  j["turn_radius_m"] = std::abs(yaw_rate) > 1e-6 ? nlohmann::ordered_json(speed / std::abs(yaw_rate)) : nlohmann::ordered_json(nullptr);
  return j;
}
}  // namespace

void add_sim_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<SimOptions>();
  CLI::App* cmd = app.add_subcommand("sim", "Run the full 6-DOF model in fast mode and print the final state");
  cmd->add_option("--config", opt->config,
                  "vehicle config (YAML): " "FILE, or NAME for config/NAME.yaml; default config/lauv.yaml, searched in the checkout, $LAUV_HIL_DATA, PREFIX/share/lauv-hil");
  cmd->add_option("--set", opt->overrides, "override a config value, KEY=VALUE (repeatable)");
  cmd->add_option("--duration", opt->duration_s, "simulated time [s]")
      ->capture_default_str()
      ->check(finite_above(0.0, kMaxDuration_s, "s"));
  cmd->add_option("--delta-s", opt->delta_s_rad, "dive-plane deflection [rad], positive dives")
      ->capture_default_str()
      ->check(finite_in(-kMaxFinCommand_rad, kMaxFinCommand_rad, "rad"));
  cmd->add_option("--delta-r", opt->delta_r_rad, "rudder deflection [rad], positive yaws to port")
      ->capture_default_str()
      ->check(finite_in(-kMaxFinCommand_rad, kMaxFinCommand_rad, "rad"));
  auto* thrust = cmd->add_option("--thrust", opt->thrust_N, "constant propeller thrust [N] (no motor dynamics)")
                     ->check(finite_in(-kMaxThrust_N, kMaxThrust_N, "N"));
  auto* rpm = cmd->add_option("--rpm", opt->rpm, "propeller speed set-point [rpm] through the thrust curve and motor lag")
                  ->check(finite_in(-kMaxRpm, kMaxRpm, "rpm"));
  thrust->excludes(rpm);
  cmd->add_option("--depth", opt->depth_m, "initial CB depth [m] (default: the config's initial position)")
      ->check(finite_in(kMinDepth_m, kMaxDepth_m, "m"));
  cmd->add_option("--roll-deg", opt->roll_deg, "initial roll angle [deg], starboard down positive (a roll decay)")
      ->capture_default_str()
      ->check(finite_in(-90.0, 90.0, "deg"));
  cmd->add_option("--delta-s-after", opt->delta_s_after, "T:RAD: set delta_s from time T on (repeatable)");
  cmd->add_option("--delta-r-after", opt->delta_r_after, "T:RAD: set delta_r from time T on (repeatable)");
  cmd->add_flag("--json", opt->json, "print the final state as one JSON object");
  cmd->add_option("--csv", opt->csv, "write the whole trajectory (every step) to this CSV file");
  cmd->callback([opt, &exit_code] {
    const std::vector<ConfigOverride> overrides = parse_overrides(opt->overrides);
    SimulationConfig config = load_simulation_config(resolve_config_argument(opt->config), overrides);
    const auto ds_schedule = parse_schedule(opt->delta_s_after, "--delta-s-after");
    const auto dr_schedule = parse_schedule(opt->delta_r_after, "--delta-r-after");

    sim::VehicleSimulation simulation(config.vehicle, config.environment, config.step_s);
    sim::InitialCondition initial = config.initial;
    if (opt->depth_m) initial.position_ned_m.z() = *opt->depth_m;
    initial.euler.phi_rad = opt->roll_deg / kDegPerRad;
    simulation.reset(initial);
    const sim::FinMixer mixer(config.vehicle.tail);

    std::unique_ptr<std::ofstream> csv;
    if (!opt->csv.empty()) {
      csv = std::make_unique<std::ofstream>(opt->csv);
      if (!*csv) throw std::runtime_error("cannot write " + opt->csv);
      *csv << "t_s,x_m,y_m,z_m,phi_deg,theta_deg,psi_deg,u_m_s,v_m_s,w_m_s,p_rad_s,q_rad_s,r_rad_s,"
              "thrust_N,rpm,delta_s_rad,delta_r_rad,submerged_fraction\n";
    }
    sim::ActuatorSetpoints setpoints;
    setpoints.propeller_rpm = opt->rpm.value_or(0.0);
    setpoints.thrust_N = opt->thrust_N;  // the paper's X_prop directly: comparable with trim
    const auto steps = static_cast<long>(std::llround(opt->duration_s / config.step_s));
    for (long i = 0; i < steps; ++i) {
      const double t = simulation.state().time_s;
      const double ds = scheduled(opt->delta_s_rad, ds_schedule, t);
      const double dr = scheduled(opt->delta_r_rad, dr_schedule, t);
      setpoints.fin_angles_rad = mixer.mix(ds, dr, 0.0);
      const sim::VehicleState* stepped = nullptr;
      try {
        stepped = &simulation.step(setpoints);
      } catch (const sim::DivergedError& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        exit_code = kExitDiverged;
        return;
      }
      const sim::VehicleState& s = *stepped;
      if (csv) {
        *csv << fmt::format("{:.2f},{:.4f},{:.4f},{:.4f},{:.3f},{:.3f},{:.3f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},"
                            "{:.4f},{:.2f},{:.5f},{:.5f},{:.4f}\n",
                            s.time_s, s.position_ned_m.x(), s.position_ned_m.y(), s.position_ned_m.z(),
                            s.euler.phi_rad * kDegPerRad, s.euler.theta_rad * kDegPerRad, s.euler.psi_rad * kDegPerRad,
                            s.nu(0), s.nu(1), s.nu(2), s.nu(3), s.nu(4), s.nu(5), s.thrust_N,
                            simulation.actuators().propeller_rpm, ds, dr, s.submerged_fraction);
        if (!*csv) throw std::runtime_error(fmt::format("cannot write {}: {}", opt->csv, std::strerror(errno)));
      }
    }
    if (csv) {  // a full disk shows at the last flush at the latest
      csv->close();
      if (!*csv) throw std::runtime_error(fmt::format("cannot write {}: {}", opt->csv, std::strerror(errno)));
    }
    if (const sim::SolverMessages m = sim::take_solver_messages(); m.count > 0)
      fmt::print(stderr, "lauv-hil sim: warning: the physics' contact solver reported {} message(s), the first: {}\n", m.count,
                 m.texts.empty() ? std::string("?") : m.texts.front());
    const sim::VehicleState& s = simulation.state();
    if (opt->json) {
      fmt::print("{}\n", state_json(s).dump());
    } else {
      fmt::print("t {:.2f} s  depth {:.3f} m  u {:.3f} v {:.3f} w {:.3f} m/s  p {:.4f} q {:.4f} r {:.4f} rad/s\n"
                 "x {:.2f} y {:.2f} m  phi {:.2f} theta {:.2f} psi {:.2f} deg  thrust {:.3f} N\n",
                 s.time_s, s.position_ned_m.z(), s.nu(0), s.nu(1), s.nu(2), s.nu(3), s.nu(4), s.nu(5),
                 s.position_ned_m.x(), s.position_ned_m.y(), s.euler.phi_rad * kDegPerRad,
                 s.euler.theta_rad * kDegPerRad, s.euler.psi_rad * kDegPerRad, s.thrust_N);
    }
    exit_code = kExitOk;
  });
}

}  // namespace lauv::bridge
