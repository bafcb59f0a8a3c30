#include "vehicle_simulation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace lauv::sim {

namespace {
RigidBodySetup body_setup(const VehicleParams& p, const EnvironmentParams&) {
  const auto& rb = p.rigid_body;
  const Vector3 r_g(0.0, 0.0, rb.z_G_m);
  // The configured inertia is about the CB; ODE wants it about the CG (parallel axes).
  Matrix3 inertia_cb = Vector3(rb.I_x_kgm2, rb.I_y_kgm2, rb.I_z_kgm2).asDiagonal();
  RigidBodySetup s;
  s.mass_kg = rb.mass_kg;
  s.inertia_at_cg_kgm2 = inertia_cb - rb.mass_kg * (r_g.squaredNorm() * Matrix3::Identity() - r_g * r_g.transpose());
  s.hull_radius_m = 0.5 * p.hull.diameter_m;
  s.hull_length_m = p.hull.length_m;
  s.hull_centre_from_cg_m = -r_g;
  return s;
}
PhysicsWorldSetup world_setup(const EnvironmentParams& env) { return PhysicsWorldSetup{env.seabed_enabled, env.seabed_depth_m}; }
}  // namespace

VehicleSimulation::VehicleSimulation(const VehicleParams& params, const EnvironmentParams& env, double step_s)
    : model_(params, env),
      actuator_dynamics_(params),
      step_s_(step_s),
      r_g_m_(0.0, 0.0, params.rigid_body.z_G_m),
      current_ned_m_s_(env.current_ned_m_s),
      own_world_(std::make_unique<PhysicsWorld>(world_setup(env))),
      body_(std::make_unique<RigidBody>(*own_world_, body_setup(params, env))) {
  reset(InitialCondition{});
}

VehicleSimulation::VehicleSimulation(const VehicleParams& params, const EnvironmentParams& env, double step_s,
                                     PhysicsWorld& world)
    : model_(params, env),
      actuator_dynamics_(params),
      step_s_(step_s),
      r_g_m_(0.0, 0.0, params.rigid_body.z_G_m),
      current_ned_m_s_(env.current_ned_m_s),
      body_(std::make_unique<RigidBody>(world, body_setup(params, env))) {
  reset(InitialCondition{});
}

VehicleSimulation::~VehicleSimulation() = default;

int VehicleSimulation::body_index() const { return body_->index(); }

VehicleSimulation::CgMotion VehicleSimulation::cg_motion_from(const Vector3& cb_position, const Matrix3& r,
                                                              const Vector6& nu) const {
  const Vector3 nu1 = nu.head<3>();
  const Vector3 nu2 = nu.tail<3>();
  CgMotion cg;
  cg.position_ned_m = cb_position + r * r_g_m_;
  cg.velocity_ned_m_s = r * (nu1 + nu2.cross(r_g_m_)) + current_ned_m_s_;
  cg.angular_velocity_ned_rad_s = r * nu2;
  return cg;
}

void VehicleSimulation::cb_motion_from(const CgMotion& cg, const Matrix3& r, Vector3& cb_position, Vector6& nu) const {
  const Vector3 nu2 = r.transpose() * cg.angular_velocity_ned_rad_s;
  const Vector3 nu1 = r.transpose() * (cg.velocity_ned_m_s - current_ned_m_s_) - nu2.cross(r_g_m_);
  cb_position = cg.position_ned_m - r * r_g_m_;
  nu << nu1, nu2;
}

void VehicleSimulation::reset(const InitialCondition& initial) {
  if (!initial.position_ned_m.allFinite() || !initial.nu.allFinite() || !std::isfinite(initial.euler.phi_rad) ||
      !std::isfinite(initial.euler.theta_rad) || !std::isfinite(initial.euler.psi_rad))
    throw std::invalid_argument("the initial state is not finite");
  const Matrix3 r = rotation_from_euler(initial.euler);
  const CgMotion cg = cg_motion_from(initial.position_ned_m, r, initial.nu);
  body_->set_pose(cg.position_ned_m, r);
  body_->set_velocity(cg.velocity_ned_m_s, cg.angular_velocity_ned_rad_s);
  actuators_ = actuator_dynamics_.initial_state();
  state_ = VehicleState{};
  step_count_ = 0;
  read_state_from_body();
}

void VehicleSimulation::read_state_from_body() {
  CgMotion cg{body_->position(), body_->linear_velocity(), body_->angular_velocity()};
  state_.body_to_earth = body_->rotation();
  cb_motion_from(cg, state_.body_to_earth, state_.position_ned_m, state_.nu);
  state_.euler = euler_from_rotation(state_.body_to_earth);
  state_.velocity_over_ground_ned_m_s = state_.body_to_earth * state_.nu.head<3>() + current_ned_m_s_;
}

const VehicleState& VehicleSimulation::step(const ActuatorSetpoints& setpoints) { return step(setpoints, {}); }

const VehicleState& VehicleSimulation::step(const ActuatorSetpoints& at_start, std::span<const TimedSetpoints> changes) {
  StepInputs inputs;
  inputs.at_start = at_start;
  inputs.changes = changes;
  inputs.current_ned_m_s = current_ned_m_s_;
  return step(inputs);
}

const VehicleState& VehicleSimulation::step(const StepInputs& inputs) {
  if (!own_world_) throw std::logic_error("a vehicle of a shared world steps with its world (begin_step, the world, end_step)");
  begin_step(inputs);
  own_world_->step(step_s_);
  return end_step(*own_world_);
}

void VehicleSimulation::begin_step(const StepInputs& inputs) {
  if (inputs.current_ned_m_s != current_ned_m_s_) {
    // Keep the motion over ground continuous; only the water moves differently from now on.
    current_ned_m_s_ = inputs.current_ned_m_s;
    read_state_from_body();
  }
  const ActuatorFaults& actuator_faults = inputs.actuator_faults;
  const ActuatorSetpoints& at_start = inputs.at_start;
  const double t0 = state_.time_s, t_end = static_cast<double>(step_count_ + 1) * step_s_;
  const ActuatorSetpoints* in_force = &at_start;
  double t_from = t0;
  for (const auto& change : inputs.changes) {
    if (!(change.t_s < t_end)) throw std::invalid_argument(fmt::format("a set-point change at {} s is not in the step [{}, {}) s", change.t_s, t0, t_end));
    const double t_change = std::max(change.t_s, t_from);
    if (t_change > t_from) actuator_dynamics_.advance(*in_force, t_change - t_from, actuators_, actuator_faults);
    in_force = &change.setpoints;
    t_from = t_change;
  }
  // (The whole step when nothing changed inside it: exactly the step, not t_end - t0.)
  actuator_dynamics_.advance(*in_force, t_from == t0 ? step_s_ : t_end - t_from, actuators_, actuator_faults);
  const ActuatorSetpoints& setpoints = *in_force;

  ModelInputs in;
  in.nu = state_.nu;
  in.depth_m = state_.position_ned_m.z();
  in.body_to_earth = state_.body_to_earth;
  in.fin_angles_rad = actuators_.fin_angles_rad;
  in.thrust_N = setpoints.thrust_N ? *setpoints.thrust_N
                                    : propeller_thrust_N(model_.params().propeller, actuators_.propeller_rpm);
  in.thrust_N *= actuator_faults.thrust_fraction;
  if (inputs.leak_weight_N != 0.0) {
    // Weight acts down in NED, at the leak's point of the hull.
    const Vector3 force_body = state_.body_to_earth.transpose() * Vector3(0.0, 0.0, inputs.leak_weight_N);
    in.external_tau.head<3>() = force_body;
    in.external_tau.tail<3>() = inputs.leak_position_from_cb_m.cross(force_body);
  }
  bool inputs_finite = std::isfinite(in.thrust_N) && in.external_tau.allFinite();
  for (double a : in.fin_angles_rad) inputs_finite = inputs_finite && std::isfinite(a);
  if (!inputs_finite) diverged("a non-finite actuator input (thrust, fin angle or external force)", in, Vector6::Zero());
  const ModelOutput out = model_.evaluate(in);
  // The velocities this step would reach: what ODE integrates, checked before ODE sees it.
  const Vector6 nu_next = state_.nu + out.nu_dot * step_s_;
  if (!out.nu_dot.allFinite() || !nu_next.allFinite()) diverged("a non-finite acceleration", in, out.nu_dot);
  if (nu_next.head<3>().cwiseAbs().maxCoeff() > kDivergedSpeed_m_s ||
      nu_next.tail<3>().cwiseAbs().maxCoeff() > kDivergedRate_rad_s)
    diverged(fmt::format("a runaway motion (beyond {} m/s or {} rad/s)", kDivergedSpeed_m_s, kDivergedRate_rad_s), in,
             out.nu_dot);

  // d/dt of the CG's velocity over ground, R [nu1_dot + nu2_dot x r_G + nu2 x (nu1 + nu2 x r_G)]
  // (the current is constant), and the angular acceleration R nu2_dot.
  const Matrix3& r = state_.body_to_earth;
  const Vector3 nu1 = state_.nu.head<3>(), nu2 = state_.nu.tail<3>();
  const Vector3 nu1_dot = out.nu_dot.head<3>(), nu2_dot = out.nu_dot.tail<3>();
  const Vector3 cg_accel_ned = r * (nu1_dot + nu2_dot.cross(r_g_m_) + nu2.cross(nu1 + nu2.cross(r_g_m_)));
  const Vector3 angular_accel_ned = r * nu2_dot;
  const Matrix3 inertia_ned = r * body_->inertia_at_cg() * r.transpose();

  body_->add_force_and_torque(body_->mass_kg() * cg_accel_ned, inertia_ned * angular_accel_ned);
  expected_cg_velocity_ned_ = body_->linear_velocity() + cg_accel_ned * step_s_;
  expected_angular_velocity_ned_ = body_->angular_velocity() + angular_accel_ned * step_s_;
  pending_in_ = in;
  pending_nu_dot_ = out.nu_dot;
  pending_submerged_fraction_ = out.submerged_fraction;
  step_begun_ = true;
}

const VehicleState& VehicleSimulation::end_step(const PhysicsWorld& world) {
  if (!step_begun_) throw std::logic_error("end_step without begin_step");
  step_begun_ = false;
  const ModelInputs& in = pending_in_;
  state_.seabed_contact = false;
  state_.vehicle_contact = false;
  for (const auto& c : world.contacts()) {
    if (c.body_a != body_->index() && c.body_b != body_->index()) continue;
    (c.body_b == WorldContact::kSeabed ? state_.seabed_contact : state_.vehicle_contact) = true;
  }
  ++step_count_;  // time from the count: no drift from summing the step
  state_.time_s = static_cast<double>(step_count_) * step_s_;
  state_.nu_dot = pending_nu_dot_;
  if (state_.seabed_contact || state_.vehicle_contact) {
    // The contact's impulse over the step, in the body frame at the CB (what an IMU feels).
    const Matrix3 r_t = state_.body_to_earth.transpose();
    const Vector3 linear = r_t * (body_->linear_velocity() - expected_cg_velocity_ned_) / step_s_;
    const Vector3 angular = r_t * (body_->angular_velocity() - expected_angular_velocity_ned_) / step_s_;
    state_.nu_dot.head<3>() += linear - angular.cross(r_g_m_);
    state_.nu_dot.tail<3>() += angular;
  }
  state_.thrust_N = in.thrust_N;
  state_.submerged_fraction = pending_submerged_fraction_;
  read_state_from_body();
  if (!state_.nu.allFinite() || !state_.position_ned_m.allFinite() || !state_.body_to_earth.allFinite())
    diverged("a non-finite state after the step", in, pending_nu_dot_);
  return state_;
}

void VehicleSimulation::diverged(const std::string& what, const ModelInputs& in, const Vector6& nu_dot) const {
  const VehicleState& s = state_;
  throw DivergedError(
      step_count_ + 1, s.time_s,
      fmt::format("the state diverged at step {} (t = {:.2f} s): {}; state: position [{:.6g}, {:.6g}, {:.6g}] m, "
                  "u v w [{:.6g}, {:.6g}, {:.6g}] m/s, p q r [{:.6g}, {:.6g}, {:.6g}] rad/s, thrust {:.6g} N, "
                  "nu_dot [{:.6g}, {:.6g}, {:.6g}, {:.6g}, {:.6g}, {:.6g}]",
                  step_count_ + 1, s.time_s, what, s.position_ned_m.x(), s.position_ned_m.y(), s.position_ned_m.z(),
                  s.nu(0), s.nu(1), s.nu(2), s.nu(3), s.nu(4), s.nu(5), in.thrust_N, nu_dot(0), nu_dot(1), nu_dot(2),
                  nu_dot(3), nu_dot(4), nu_dot(5)));
}

}  // namespace lauv::sim
