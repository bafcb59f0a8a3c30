#include "simulation_config.h"

#include "angle_units.h"
#include "bridge_config.h"
#include "geomagnetic_field.h"

#include <fmt/format.h>

#include <numbers>

namespace lauv::bridge {

namespace {
using sim::kRadPerDeg;
constexpr double kBig = 1e6;

void noise_schema(ParamSchema& s, sim::NoiseParams& n, const std::string& unit, double max_value) {
  s.number("noise_std", &n.noise_std, 0.0, max_value, unit, "white noise standard deviation")
      .number("bias", &n.bias, -max_value, max_value, unit, "constant offset")
      .number("random_walk_per_sqrt_s", &n.random_walk_per_sqrt_s, 0.0, max_value, unit + "/sqrt(s)",
              "bias random walk (grows with the square root of time)")
      .number("quantum", &n.quantum, 0.0, max_value, unit, "resolution (0 = continuous)");
}

void vehicle_schema(ParamSchema& v, sim::VehicleParams& p) {
  v.text("name", &p.name, "a name for logs");
  v.choice(
       "fin_lift_model", {"local_flow", "paper"},
       [&p](size_t i) { p.fin_lift_model = i == 0 ? sim::FinLiftModel::kLocalFlow : sim::FinLiftModel::kPaper; },
       "local_flow: each fin's lift from its own flow (angle of attack = deflection + induced angle, with "
       "stall; adds the fins' roll damping); paper: the paper's lumped L(nu)")
      .defaulted("local_flow");

  auto& rb = v.section("rigid_body", "mass properties; body origin at the centre of buoyancy (CB)");
  rb.number("mass_kg", &p.rigid_body.mass_kg, 0.1, 1e4, "kg", "m")
      .number("weight_N", &p.rigid_body.weight_N, 0.1, 1e5, "N", "W")
      .number("buoyancy_N", &p.rigid_body.buoyancy_N, 0.1, 1e5, "N", "B (W - B < 0: slightly buoyant)")
      .number("z_G_m", &p.rigid_body.z_G_m, -1.0, 1.0, "m", "CG below the CB")
      .number("I_x_kgm2", &p.rigid_body.I_x_kgm2, 1e-4, 1e4, "kg m^2", "rigid-body roll inertia about the CB")
      .number("I_y_kgm2", &p.rigid_body.I_y_kgm2, 1e-4, 1e4, "kg m^2", "rigid-body pitch inertia about the CB")
      .number("I_z_kgm2", &p.rigid_body.I_z_kgm2, 1e-4, 1e4, "kg m^2", "rigid-body yaw inertia about the CB");

  auto& am = v.section("added_mass", "added-mass derivatives (SNAME, negative)");
  am.number("X_udot_kg", &p.added_mass.X_udot_kg, -1e4, 0.0, "kg", "X_u-dot")
      .number("Y_vdot_kg", &p.added_mass.Y_vdot_kg, -1e4, 0.0, "kg", "Y_v-dot")
      .number("Z_wdot_kg", &p.added_mass.Z_wdot_kg, -1e4, 0.0, "kg", "Z_w-dot")
      .number("K_pdot_kgm2", &p.added_mass.K_pdot_kgm2, -1e4, 0.0, "kg m^2", "K_p-dot")
      .number("M_qdot_kgm2", &p.added_mass.M_qdot_kgm2, -1e4, 0.0, "kg m^2", "M_q-dot")
      .number("N_rdot_kgm2", &p.added_mass.N_rdot_kgm2, -1e4, 0.0, "kg m^2", "N_r-dot");

  auto& ld = v.section("linear_damping", "linear damping derivatives (SNAME: force = X_u u, ...)");
  auto& l = p.linear_damping;
  ld.number("X_u", &l.X_u, -kBig, 0.0, "N s/m", "surge")
      .number("Y_v", &l.Y_v, -kBig, 0.0, "N s/m", "sway")
      .number("Y_r", &l.Y_r, -kBig, kBig, "N s/rad", "sway from yaw rate")
      .number("Z_w", &l.Z_w, -kBig, 0.0, "N s/m", "heave")
      .number("Z_q", &l.Z_q, -kBig, kBig, "N s/rad", "heave from pitch rate")
      .number("K_p", &l.K_p, -kBig, 0.0, "N m s/rad", "roll")
      .number("M_w", &l.M_w, -kBig, kBig, "N s", "pitch from heave")
      .number("M_q", &l.M_q, -kBig, 0.0, "N m s/rad", "pitch")
      .number("N_v", &l.N_v, -kBig, kBig, "N s", "yaw from sway")
      .number("N_r", &l.N_r, -kBig, 0.0, "N m s/rad", "yaw");

  auto& qd = v.section("quadratic_damping", "quadratic damping derivatives (force = X_u|u| u |u|, ...)");
  auto& q = p.quadratic_damping;
  qd.number("X_u|u|", &q.X_uu, -kBig, 0.0, "N s^2/m^2", "surge")
      .number("Y_v|v|", &q.Y_vv, -kBig, 0.0, "N s^2/m^2", "sway")
      .number("Y_r|r|", &q.Y_rr, -kBig, kBig, "N s^2/rad^2", "sway from yaw rate")
      .number("Z_w|w|", &q.Z_ww, -kBig, 0.0, "N s^2/m^2", "heave")
      .number("Z_q|q|", &q.Z_qq, -kBig, kBig, "N s^2/rad^2", "heave from pitch rate")
      .number("K_p|p|", &q.K_pp, -kBig, 0.0, "N m s^2/rad^2", "roll")
      .number("M_w|w|", &q.M_ww, -kBig, kBig, "N s^2/m", "pitch from heave")
      .number("M_q|q|", &q.M_qq, -kBig, 0.0, "N m s^2/rad^2", "pitch")
      .number("N_v|v|", &q.N_vv, -kBig, kBig, "N s^2/m", "yaw from sway")
      .number("N_r|r|", &q.N_rr, -kBig, 0.0, "N m s^2/rad^2", "yaw");

  auto& li = v.section("lift", "body and fin lift proportional to u (force = Z_uw u w, ...)");
  auto& a = p.lift;
  li.number("Y_uv", &a.Y_uv, -kBig, kBig, "kg/m", "")
      .number("Y_ur", &a.Y_ur, -kBig, kBig, "kg/rad", "")
      .number("Z_uw", &a.Z_uw, -kBig, kBig, "kg/m", "")
      .number("Z_uq", &a.Z_uq, -kBig, kBig, "kg/rad", "")
      .number("M_uw", &a.M_uw, -kBig, kBig, "kg", "")
      .number("M_uq", &a.M_uq, -kBig, kBig, "kg m/rad", "")
      .number("N_uv", &a.N_uv, -kBig, kBig, "kg", "")
      .number("N_ur", &a.N_ur, -kBig, kBig, "kg m/rad", "");

  auto& tail = v.section("tail", "control fins, each driven by its own servo");
  tail.number("lift_N_per_rad_per_u2", &p.tail.lift_N_per_rad_per_u2, 0.0, 1e4, "N/(rad (m/s)^2)",
              "lift of one fin per radian at 1 m/s")
      .number("x_m", &p.tail.x_m, -10.0, 10.0, "m", "fins' centre of pressure along x from the CB")
      .number("radius_m", &p.tail.radius_m, 0.0, 2.0, "m", "fins' centre of pressure from the hull axis")
      .number("max_angle_deg", &p.tail.max_angle_rad, 0.0, 90.0, "deg", "mechanical stop (+-)", kRadPerDeg)
      .number("slew_rate_deg_s", &p.tail.slew_rate_rad_s, 1.0, 1e4, "deg/s", "servo slew-rate limit", kRadPerDeg)
      .number("stall_angle_deg", &p.tail.stall_angle_rad, 1.0, 90.0, "deg",
              "local_flow: angle of attack where a fin's lift stops growing", kRadPerDeg)
      .defaulted("30");
  tail.list(
      "fins", "one entry per servo, in servo order", 1, 8, [&p](size_t n) { p.tail.fins.resize(n); },
      [&p](ParamSchema& f, size_t i) {
        auto& fin = p.tail.fins[i];
        f.text("name", &fin.name, "for logs")
            .number("position_angle_deg", &fin.position_angle_rad, -360.0, 360.0, "deg",
                    "about +x from starboard (0) towards down (90)", kRadPerDeg)
            .number("lift_sign", &fin.lift_sign, -1.0, 1.0, "",
                    "+1: a positive deflection rolls the vehicle positively (starboard down); -1 the other way");
      });

  auto& prop = v.section("propeller", "thruster and its motor");
  prop.number("thrust_k2_N_per_rpm2", &p.propeller.thrust_k2_N_per_rpm2, 0.0, 1.0, "N/rpm^2", "X_prop = k2 n|n| + k1 n")
      .number("thrust_k1_N_per_rpm", &p.propeller.thrust_k1_N_per_rpm, -1.0, 1.0, "N/rpm", "linear term of the thrust curve")
      .number("roll_moment_per_thrust_m", &p.propeller.roll_moment_per_thrust_m, -1.0, 1.0, "m",
              "propeller reaction torque K = c X_prop (paper: -0.06)")
      .boolean("roll_moment_enabled", &p.propeller.roll_moment_enabled, "apply the reaction torque")
      .number("motor_time_constant_s", &p.propeller.motor_time_constant_s, 0.0, 10.0, "s", "first-order speed lag")
      .number("max_rpm", &p.propeller.max_rpm, 1.0, 1e5, "rpm", "shaft speed limit (+-)");

  auto& hull = v.section("hull", "geometry for the surface and the seabed");
  hull.number("length_m", &p.hull.length_m, 0.1, 20.0, "m", "overall length")
      .number("diameter_m", &p.hull.diameter_m, 0.01, 5.0, "m", "hull diameter")
      .integer("buoyancy_slices", &p.hull.buoyancy_slices, 1, 200, "slices for the partly emerged hull");
}

void environment_schema(ParamSchema& e, SimulationConfig& c) {
  sim::EnvironmentParams& env = c.environment;
  e.number("gravity_m_s2", &env.gravity_m_s2, 9.7, 9.9, "m/s^2", "g")
      .number("water_density_kg_m3", &env.water_density_kg_m3, 990.0, 1050.0, "kg/m^3", "for pressure sensing")
      .number("atmospheric_pressure_Pa", &env.atmospheric_pressure_Pa, 8e4, 1.1e5, "Pa", "at the surface")
      .vector3("current_ned_m_s", &env.current_ned_m_s, -5.0, 5.0, "m/s", "constant water current, NED")
      .boolean("surface_enabled", &env.surface_enabled, "model the sea surface (the hull can emerge)")
      .boolean("seabed_enabled", &env.seabed_enabled, "a flat seabed with contact")
      .number("seabed_depth_m", &env.seabed_depth_m, 0.5, 11000.0, "m", "depth of the seabed")
      .number("sound_speed_m_s", &env.sound_speed_m_s, 1400.0, 1600.0, "m/s", "for acoustic travel times")
      .number("surface_temperature_degC", &env.surface_temperature_degC, -2.0, 40.0, "degC", "water at the surface")
      .number("temperature_gradient_degC_per_m", &env.temperature_gradient_degC_per_m, -1.0, 1.0, "degC/m",
              "change with depth")
      .vector3("magnetic_field_ned_T", &env.magnetic_field_ned_T, -1e-4, 1e-4, "T",
               "earth field, NED (used with magnetic_model: fixed)")
      .choice(
          "magnetic_model", {"fixed", "wmm2025"},
          [&c](size_t i) { c.magnetic_model = i == 0 ? MagneticModelChoice::kFixed : MagneticModelChoice::kWmm2025; },
          "fixed: magnetic_field_ned_T as given; wmm2025: the World Magnetic Model's field at the origin and "
          "magnetic_date_year (GeographicLib)")
      .defaulted("fixed")
      .number("magnetic_date_year", &c.magnetic_date_year, 2025.0, 2030.0, "year",
              "decimal year for the magnetic model (2027.0 = 1 January 2027)")
      .defaulted(fmt::format("{}", c.magnetic_date_year))
      .number("origin_latitude_deg", &env.origin_latitude_deg, -89.0, 89.0, "deg", "NED origin")
      .number("origin_longitude_deg", &env.origin_longitude_deg, -180.0, 180.0, "deg", "NED origin");
  e.list(
      "lbl_beacons", "acoustic transponders for LBL navigation", 0, 8, [&env](size_t n) { env.lbl_beacons.resize(n); },
      [&env](ParamSchema& b, size_t i) {
        b.integer("id", &env.lbl_beacons[i].id, 0, 7, "beacon number (bit in the ping request's mask)")
            .vector3("position_ned_m", &env.lbl_beacons[i].position_ned_m, -1e5, 1e5, "m", "north, east, depth");
      });
}

void sensors_schema(ParamSchema& s, sim::SensorParams& p) {
  auto& ahrs = s.section("ahrs", "attitude and heading reference system");
  ahrs.vector3("position_m", &p.ahrs.position_m, -5.0, 5.0, "m", "from the CB, body frame");
  noise_schema(ahrs.section("euler", "Euler angles"), p.ahrs.euler_rad, "rad", 1.0);
  noise_schema(ahrs.section("angular_rate", "angular rates"), p.ahrs.angular_rate_rad_s, "rad/s", 1.0);
  noise_schema(ahrs.section("specific_force", "accelerometers"), p.ahrs.specific_force_m_s2, "m/s^2", 10.0);
  noise_schema(ahrs.section("magnetic_field", "magnetometers"), p.ahrs.magnetic_field_T, "T", 1e-4);

  auto& depth = s.section("depth", "pressure sensor");
  depth.vector3("position_m", &p.depth.position_m, -5.0, 5.0, "m", "from the CB, body frame");
  noise_schema(depth.section("pressure", "absolute pressure"), p.depth.pressure_Pa, "Pa", 1e5);
  noise_schema(depth.section("temperature", "water temperature"), p.depth.temperature_degC, "degC", 10.0);

  auto& gps = s.section("gps", "GPS receiver (fix only with the antenna out of the water)");
  gps.vector3("antenna_position_m", &p.gps.antenna_position_m, -5.0, 5.0, "m", "from the CB, body frame")
      .number("max_fix_depth_m", &p.gps.max_fix_depth_m, -1.0, 1.0, "m", "antenna depth beyond which the fix is lost")
      .number("reacquire_time_s", &p.gps.reacquire_time_s, 0.0, 600.0, "s", "dry time before the first fix")
      .integer("satellites", &p.gps.satellites, 0, 64, "satellites reported with a fix")
      .number("hdop", &p.gps.hdop, 0.1, 99.0, "", "horizontal dilution of precision reported with a fix");
  noise_schema(gps.section("horizontal_position", "position noise, north and east each"), p.gps.horizontal_position_m,
               "m", 100.0);
}
}  // namespace

ParamSchema simulation_schema(SimulationConfig& c) {
  ParamSchema root;
  vehicle_schema(root.section("vehicle", "the vehicle model (paper's coefficients)"), c.vehicle);
  environment_schema(root.section("environment", "sea, current, fields"), c);
  sensors_schema(root.section("sensors", "sensor models: truth to samples"), c.sensors);
  auto& sim = root.section("simulation", "stepping and the initial state");
  sim.number("step_s", &c.step_s, 1e-4, 0.1, "s", "fixed physics step (paper: 0.01)")
      .unsigned64("seed", &c.seed, "run seed for every random stream (noise, faults)");
  auto& init = sim.section("initial", "initial state of the CB");
  init.vector3("position_ned_m", &c.initial.position_ned_m, -1e5, 1e5, "m", "north, east, depth")
      .number("heading_deg", &c.initial.euler.psi_rad, -360.0, 360.0, "deg", "psi", kRadPerDeg)
      .number("surge_m_s", &c.initial.nu(0), -3.0, 3.0, "m/s", "initial u through the water");
  return root;
}

ConfigOverride parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("expected KEY=VALUE, e.g. vehicle.propeller.roll_moment_enabled=false, got '" + text + "'");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

std::string apply_config_override(YAML::Node root, const ConfigOverride& o) {
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const size_t dot = o.key.find('.', start);
    parts.push_back(o.key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  std::string claimed;  // the shallowest section this override created, if any
  std::string path;
  YAML::Node node;
  node.reset(root);  // Node::operator= would overwrite the root's content: reset re-points
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    path += (path.empty() ? "" : ".") + parts[i];
    if (!node.IsMap()) throw ConfigError::in_override(o.key, o.value, "'" + parts[i] + "' is not inside a mapping");
    // Optional sections may be absent from the file: create them; the schema validates the key.
    if (!node[parts[i]]) {
      node[parts[i]] = YAML::Node(YAML::NodeType::Map);
      if (claimed.empty()) claimed = path;
    }
    const YAML::Node child = node[parts[i]];
    node.reset(child);
  }
  if (node.IsMap() && node[parts.back()] && node[parts.back()].IsSequence()) {
    // A list (a vector: environment.current_ned_m_s=[0.3, 0, 0]) is replaced by the list given;
    // the schema checks its length and values as it would in the file.
    YAML::Node list;
    try {
      list = YAML::Load(o.value);
    } catch (const YAML::Exception&) {
    }
    if (!list.IsSequence()) throw ConfigError::in_override(o.key, o.value, "names a list: give one, e.g. [0.3, 0, 0]");
    for (const auto& item : list)
      if (!item.IsScalar()) throw ConfigError::in_override(o.key, o.value, "takes a list of single values");
    node[parts.back()] = list;
    return claimed.empty() ? o.key : claimed;
  }
  if (!node.IsMap() || (node[parts.back()] && !node[parts.back()].IsScalar()))
    throw ConfigError::in_override(o.key, o.value, "names a key that is not a single value");
  // A new node: the one it replaces keeps its line in the file, which would be named in errors.
  node[parts.back()] = YAML::Node(o.value);
  return claimed.empty() ? o.key : claimed;
}

void resolve_environment(SimulationConfig& c, const std::string& file) {
  if (c.magnetic_model != MagneticModelChoice::kWmm2025) return;
  try {
    // At the NED origin, sea level: over a vehicle's range (km) the field changes by far less
    // than the AHRS noise, so one vector serves the whole run.
    const MagneticSample s = magnetic_field("wmm2025", c.environment.origin_latitude_deg,
                                            c.environment.origin_longitude_deg, 0.0, c.magnetic_date_year);
    c.environment.magnetic_field_ned_T = s.field_ned_T;
    c.magnetic_declination_deg = s.declination_deg;
  } catch (const GeomagneticError& e) {
    throw ConfigError(file, 0, "environment.magnetic_model", e.what());
  }
}

SimulationConfig load_simulation_config(const std::string& file) { return load_simulation_config(file, {}); }

SimulationConfig load_simulation_config(const std::string& file, const std::vector<ConfigOverride>& overrides) {
  // One file holds the simulation and the bus wiring: validate it whole, keep the simulation.
  return load_bridge_config(file, overrides).simulation;
}

}  // namespace lauv::bridge
