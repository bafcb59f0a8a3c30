#include "trim_command.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "angle_units.h"
#include "commands/cli_checks.h"
#include "config/data_paths.h"
#include "config/simulation_config.h"
#include "runtime/exit_status.h"
#include "trim.h"

namespace lauv::bridge {

namespace {
using sim::kDegPerRad;

struct TrimOptions {
  std::string config;  // empty: the shipped config/lauv.yaml (data_paths.h)
  std::vector<std::string> overrides;
  std::optional<double> delta_s_rad;
  std::optional<double> theta_deg;
  std::optional<double> z_G_m;
  double u_m_s = 1.55;
  bool json = false;
  std::string fit_thrust;
};

nlohmann::ordered_json pole_json(const std::complex<double>& p) {
  if (std::abs(p.imag()) < 1e-9) return p.real();
  return {{"re", p.real()}, {"im", p.imag()}};
}

std::string pole_text(const std::complex<double>& p) {
  if (std::abs(p.imag()) < 1e-9) return fmt::format("{:.3f}", p.real());
  return fmt::format("{:.3f}{:+.3f}i", p.real(), p.imag());
}

// Fits X_prop = k2 n|n| + k1 n through two (rpm, steady surge) points, the steady thrust
// at each surge coming from the trim at delta_s = 0 (straight flight).
int fit_thrust(const sim::TrimSolver& solver, const std::string& spec) {
  double rpm[2], u[2];
  char extra = 0;
  const auto good = [](double rpm_value, double u_value) {
    return std::isfinite(rpm_value) && rpm_value > 0 && rpm_value <= 1e5 && std::isfinite(u_value) && u_value >= 0.05 &&
           u_value <= 5.0;
  };
  if (std::sscanf(spec.c_str(), "%lf:%lf,%lf:%lf%c", &rpm[0], &u[0], &rpm[1], &u[1], &extra) != 4 || rpm[0] == rpm[1] ||
      !good(rpm[0], u[0]) || !good(rpm[1], u[1])) {
    fmt::print(stderr, "error: --fit-thrust expects RPM1:U1,RPM2:U2 with two different speeds in (0, 100000] rpm and "
                       "surges in [0.05, 5] m/s, e.g. 900:1.0,1150:1.3\n");
    return kExitBadArguments;
  }
  double thrust[2];
  for (int i = 0; i < 2; ++i) {
    const auto outcome = solver.solve_for_delta_s(0.0, u[i]);
    if (!outcome.point) {
      fmt::print(stderr, "error: no straight-flight trim at u = {} m/s\n", u[i]);
      return kExitNoEquilibrium;
    }
    thrust[i] = outcome.point->x_prop_N;
  }
  // [n0^2 n0; n1^2 n1] [k2 k1]' = [T0 T1]'
  const double det = rpm[0] * rpm[0] * rpm[1] - rpm[1] * rpm[1] * rpm[0];
  const double k2 = (thrust[0] * rpm[1] - thrust[1] * rpm[0]) / det;
  const double k1 = (rpm[0] * rpm[0] * thrust[1] - rpm[1] * rpm[1] * thrust[0]) / det;
  fmt::print("# straight-flight thrust from trim (delta_s = 0): {} rpm -> u {} m/s needs {:.5f} N; {} rpm -> u {} m/s needs {:.5f} N\n",
             rpm[0], u[0], thrust[0], rpm[1], u[1], thrust[1]);
  fmt::print("thrust_k2_N_per_rpm2: {:.6e}\nthrust_k1_N_per_rpm: {:.6e}\n", k2, k1);
  return kExitOk;
}
}  // namespace

void add_trim_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<TrimOptions>();
  CLI::App* cmd = app.add_subcommand("trim", "Vertical-plane equilibrium and poles (the paper's Tables I and II)");
  cmd->add_option("--config", opt->config,
                  "vehicle config (YAML): " "FILE, or NAME for config/NAME.yaml; default config/lauv.yaml, searched in the checkout, $LAUV_HIL_DATA, PREFIX/share/lauv-hil");
  cmd->add_option("--set", opt->overrides, "override a config value, KEY=VALUE (repeatable)");
  auto* ds = cmd->add_option("--delta-s", opt->delta_s_rad, "horizontal-fin (dive) angle [rad], positive dives")
                 ->check(finite_in(-std::numbers::pi / 2, std::numbers::pi / 2, "rad"));
  auto* th = cmd->add_option("--theta-deg", opt->theta_deg, "impose the pitch [deg] and solve delta_s (inverse trim)")
                 ->check(finite_in(-90.0, 90.0, "deg"));
  ds->excludes(th);
  cmd->add_option("--zg", opt->z_G_m, "CG below the CB [m] (default: the config's)")->check(finite_in(-0.5, 0.5, "m"));
  cmd->add_option("--u", opt->u_m_s, "surge held [m/s]")->capture_default_str()->check(finite_in(0.05, 5.0, "m/s"));
  cmd->add_flag("--json", opt->json, "one JSON object on stdout");
  cmd->add_option("--fit-thrust", opt->fit_thrust,
                  "fit the thrust curve through RPM1:U1,RPM2:U2 steady straight-flight points and print it");
  cmd->callback([opt, &exit_code] {
    const std::vector<ConfigOverride> overrides = parse_overrides(opt->overrides);
    SimulationConfig config = load_simulation_config(resolve_config_argument(opt->config), overrides);
    if (opt->z_G_m) config.vehicle.rigid_body.z_G_m = *opt->z_G_m;
    const sim::TrimSolver solver(config.vehicle, config.environment);
    if (!opt->fit_thrust.empty()) {
      exit_code = fit_thrust(solver, opt->fit_thrust);
      return;
    }
    if (!opt->delta_s_rad && !opt->theta_deg) throw CLI::ValidationError("trim", "give --delta-s RAD or --theta-deg DEG");
    const sim::TrimOutcome outcome = opt->theta_deg ? solver.solve_for_theta(*opt->theta_deg / kDegPerRad, opt->u_m_s)
                                                    : solver.solve_for_delta_s(*opt->delta_s_rad, opt->u_m_s);
    if (!outcome.point) {
      if (opt->json) {
        fmt::print("{}\n", nlohmann::ordered_json{{"error", outcome.failure}}.dump());
      }
      fmt::print(stderr, "no equilibrium: {}\n", outcome.failure);
      exit_code = kExitNoEquilibrium;
      return;
    }
    const sim::TrimPoint& p = *outcome.point;
    if (opt->json) {
      nlohmann::ordered_json poles = nlohmann::ordered_json::array();
      for (const auto& pole : p.poles) poles.push_back(pole_json(pole));
      const nlohmann::ordered_json j{{"delta_s", p.delta_s_rad}, {"zg", p.z_G_m},          {"x_prop", p.x_prop_N},
                             {"u", p.u_m_s},             {"w", p.w_m_s},           {"theta_deg", p.theta_rad * kDegPerRad},
                             {"zdot", p.zdot_m_s},       {"poles", poles}};
      fmt::print("{}\n", j.dump());
    } else {
      std::vector<std::string> poles;
      for (const auto& pole : p.poles) poles.push_back(pole_text(pole));
      fmt::print("delta_s  {:.5f} rad\nz_G      {:.3f} m\nX_prop   {:.4f} N\nu        {:.3f} m/s\nw        {:.4f} m/s\n"
                 "theta    {:.2f} deg\nzdot     {:.3f} m/s\npoles    {} 1/s\n",
                 p.delta_s_rad, p.z_G_m, p.x_prop_N, p.u_m_s, p.w_m_s, p.theta_rad * kDegPerRad, p.zdot_m_s,
                 fmt::join(poles, ", "));
    }
    exit_code = kExitOk;
  });
}

}  // namespace lauv::bridge
