#include "vehicle_simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "trim.h"
#include "vehicle_fixture.h"

namespace lauv::sim {
namespace {

TEST(VehicleSimulation, CbCgConversionIsExact) {
  auto c = test::lauv_4fin();
  c.environment.current_ned_m_s = Vector3(0.3, -0.2, 0.05);
  VehicleSimulation sim(c.vehicle, c.environment);
  Vector6 nu;
  nu << 1.4, -0.1, 0.08, 0.2, -0.15, 0.3;
  const Vector3 cb(3.0, -2.0, 7.0);
  const Matrix3 r = rotation_from_euler({0.2, -0.3, 1.2});
  const auto cg = sim.cg_motion_from(cb, r, nu);
  // The CG is z_G below the CB along body z.
  EXPECT_NEAR((cg.position_ned_m - cb - r * Vector3(0, 0, 0.01)).norm(), 0.0, 1e-15);
  Vector3 cb_back;
  Vector6 nu_back;
  sim.cb_motion_from(cg, r, cb_back, nu_back);
  EXPECT_NEAR((cb_back - cb).norm(), 0.0, 1e-14);
  EXPECT_NEAR((nu_back - nu).norm(), 0.0, 1e-14);

  // Through ODE: the state read back after reset is what was set.
  sim.reset({cb, {0.2, -0.3, 1.2}, nu});
  EXPECT_NEAR((sim.state().nu - nu).norm(), 0.0, 1e-12);
  EXPECT_NEAR((sim.state().position_ned_m - cb).norm(), 0.0, 1e-12);
  EXPECT_NEAR(sim.state().euler.psi_rad, 1.2, 1e-12);
}

TEST(VehicleSimulation, OdeStepFollowsTheModelsAcceleration) {
  // With tiny steps, the velocity change over one step is the model's nu_dot: the force and
  // torque handed to ODE reproduce M^-1 (tau - C nu - D nu - L nu - g), full M included.
  const auto& c = test::lauv_4fin();
  VehicleSimulation sim(c.vehicle, c.environment, 1e-6);
  Vector6 nu;
  nu << 1.2, 0.1, -0.05, 0.3, 0.2, -0.25;
  sim.reset({Vector3(0, 0, 10), {0.3, 0.2, 0.5}, nu});
  ActuatorSetpoints sp;
  sp.thrust_N = 8.0;
  sp.fin_angles_rad = {0.0, 0.0, 0.0, 0.0};
  const Vector6 before = sim.state().nu;
  const VehicleState& after = sim.step(sp);
  const Vector6 finite_difference = (after.nu - before) / 1e-6;
  EXPECT_NEAR((finite_difference - after.nu_dot).norm(), 0.0, 1e-4 * after.nu_dot.norm());
  EXPECT_GT(after.nu_dot.norm(), 0.1);
}

TEST(VehicleSimulation, StraightRunConvergesToTrim) {
  auto c = test::lauv_4fin();
  c.vehicle.propeller.roll_moment_enabled = false;
  const TrimSolver solver(c.vehicle, c.environment);
  for (double delta_s : {0.0, 0.01}) {
    const auto trim = solver.solve_for_delta_s(delta_s, 1.55);
    ASSERT_TRUE(trim.point);
    VehicleSimulation sim(c.vehicle, c.environment);
    sim.reset({Vector3(0, 0, 20), {}, Vector6::Zero()});
    ActuatorSetpoints sp;
    sp.thrust_N = trim.point->x_prop_N;
    sp.fin_angles_rad = FinMixer(c.vehicle.tail).mix(delta_s, 0, 0);
    for (int i = 0; i < 20000; ++i) sim.step(sp);
    const VehicleState& s = sim.state();
    EXPECT_NEAR(s.nu(0), trim.point->u_m_s, 1e-3);
    EXPECT_NEAR(s.nu(2), trim.point->w_m_s, 1e-3);
    EXPECT_NEAR(s.euler.theta_rad, trim.point->theta_rad, 1e-3);
    EXPECT_NEAR(s.nu(4), 0.0, 1e-6);
    EXPECT_NEAR(s.euler.phi_rad, 0.0, 1e-9);
  }
}

TEST(VehicleSimulation, PropellerTorqueHeelsTheVehicle) {
  // Alone, the -0.06 X_prop reaction torque heels the vehicle until z_G W sin(phi) balances it.
  const auto& c = test::lauv_4fin();
  VehicleSimulation sim(c.vehicle, c.environment);
  sim.reset({Vector3(0, 0, 20), {}, Vector6::Zero()});
  ActuatorSetpoints sp;
  sp.thrust_N = 9.574;
  sp.fin_angles_rad = {0, 0, 0, 0};
  for (int i = 0; i < 6000; ++i) sim.step(sp);
  const double expected_phi = std::asin(-0.06 * 9.574 / (0.01 * 176.0));
  EXPECT_NEAR(sim.state().euler.phi_rad, expected_phi, 0.02);
  EXPECT_NEAR(expected_phi * 180 / std::numbers::pi, -19.0, 0.2);
}

TEST(VehicleSimulation, FloatsAtTheSurfaceInsteadOfLeavingTheWater) {
  const auto& c = test::lauv_4fin();
  VehicleSimulation sim(c.vehicle, c.environment);
  sim.reset({Vector3(0, 0, 1.0), {}, Vector6::Zero()});
  ActuatorSetpoints idle;
  idle.fin_angles_rad = {0, 0, 0, 0};
  double min_depth = 1e9;
  for (int i = 0; i < 30000; ++i) {
    sim.step(idle);
    if (i > 20000) min_depth = std::min(min_depth, sim.state().depth_m());
  }
  const double radius = 0.075;
  // Afloat: the wet fraction balances the weight, 176/177 of the hull volume, so the CB sits
  // just below the waterline, and it stays there.
  EXPECT_NEAR(sim.state().submerged_fraction, 176.0 / 177.0, 2e-3);
  EXPECT_GT(sim.state().depth_m(), 0.0);
  EXPECT_LT(sim.state().depth_m(), radius);
  EXPECT_GT(min_depth, 0.0);
  EXPECT_NEAR(sim.state().nu(2), 0.0, 1e-4);
}

TEST(VehicleSimulation, CurrentCarriesTheVehicleOverGround) {
  auto c = test::lauv_4fin();
  c.environment.current_ned_m_s = Vector3(0.5, 0.2, 0.0);
  c.vehicle.rigid_body.buoyancy_N = c.vehicle.rigid_body.weight_N;  // neutral: no rising
  VehicleSimulation sim(c.vehicle, c.environment);
  // At rest in the water: it drifts with the current, nu stays (almost) zero.
  sim.reset({Vector3(0, 0, 10), {}, Vector6::Zero()});
  ActuatorSetpoints idle;
  for (int i = 0; i < 1000; ++i) sim.step(idle);
  EXPECT_NEAR(sim.state().position_ned_m.x(), 5.0, 1e-6);
  EXPECT_NEAR(sim.state().position_ned_m.y(), 2.0, 1e-6);
  EXPECT_NEAR(sim.state().nu.head<2>().norm(), 0.0, 1e-9);
}

TEST(VehicleSimulation, SeabedStopsTheHull) {
  auto c = test::lauv_4fin();
  c.environment.seabed_enabled = true;
  c.environment.seabed_depth_m = 5.0;
  c.vehicle.rigid_body.buoyancy_N = 170.0;  // heavy: it sinks
  VehicleSimulation sim(c.vehicle, c.environment);
  sim.reset({Vector3(0, 0, 4.0), {}, Vector6::Zero()});
  ActuatorSetpoints idle;
  bool touched = false;
  for (int i = 0; i < 3000; ++i) touched |= sim.step(idle).seabed_contact;
  EXPECT_TRUE(touched);
  // Resting on the bottom: the hull axis one radius above the seabed (a little penetration).
  EXPECT_NEAR(sim.state().depth_m(), 5.0 - 0.075, 0.01);
  EXPECT_NEAR(sim.state().nu(2), 0.0, 1e-3);
}

TEST(VehicleSimulation, RudderGivesASteadyTurn) {
  const auto& c = test::lauv_4fin();
  VehicleSimulation sim(c.vehicle, c.environment);
  sim.reset({Vector3(0, 0, 20), {}, Vector6::Zero()});
  ActuatorSetpoints sp;
  sp.propeller_rpm = 1150;
  sp.fin_angles_rad = FinMixer(c.vehicle.tail).mix(0.0, 0.1, 0.0);
  for (int i = 0; i < 12000; ++i) sim.step(sp);
  const double r1 = sim.state().nu(5);
  for (int i = 0; i < 1000; ++i) sim.step(sp);
  // Positive delta_r yaws to port: r < 0, steady.
  EXPECT_LT(r1, -0.05);
  EXPECT_NEAR(sim.state().nu(5), r1, 1e-3);
}

TEST(VehicleSimulation, ThrustCurveGivesTheOnboardSpeedMap) {
  // 900 rpm -> 1.0 m/s and 1150 rpm -> 1.3 m/s in steady straight flight, full 6-DOF with
  // the propeller torque on.
  const auto& c = test::lauv_4fin();
  for (auto [rpm, speed] : {std::pair{900.0, 1.0}, {1150.0, 1.3}}) {
    VehicleSimulation sim(c.vehicle, c.environment);
    sim.reset({Vector3(0, 0, 30), {}, Vector6::Zero()});
    ActuatorSetpoints sp;
    sp.propeller_rpm = rpm;
    sp.fin_angles_rad = {0, 0, 0, 0};
    for (int i = 0; i < 9000; ++i) sim.step(sp);
    EXPECT_NEAR(sim.state().nu(0), speed, 0.005) << rpm;
  }
}

// A non-finite input, or a motion that has blown up, is DivergedError naming the step and the
// state; ODE never sees it (it would abort the process) and the state stays the last good one.
TEST(VehicleSimulation, NonFiniteOrRunawayStepsAreDivergedNotHandedToOde) {
  const auto& c = test::lauv_4fin();
  VehicleSimulation sim(c.vehicle, c.environment);
  InitialCondition start;
  start.position_ned_m = Vector3(0, 0, 10);
  start.nu(0) = 1.2;
  sim.reset(start);
  ActuatorSetpoints setpoints;
  setpoints.fin_angles_rad.assign(c.vehicle.tail.fins.size(), 0.0);
  setpoints.thrust_N = 10.0;
  for (int i = 0; i < 3; ++i) sim.step(setpoints);
  const Vector6 good_nu = sim.state().nu;
  setpoints.thrust_N = std::nan("");
  try {
    sim.step(setpoints);
    FAIL() << "a NaN thrust was stepped";
  } catch (const DivergedError& e) {
    EXPECT_EQ(e.step(), 4);
    EXPECT_DOUBLE_EQ(e.time_s(), 0.03);
    const std::string what = e.what();
    EXPECT_NE(what.find("the state diverged at step 4 (t = 0.03 s): a non-finite actuator input"), std::string::npos) << what;
    const VehicleState& last = sim.state();
    EXPECT_NE(what.find(fmt::format("state: position [{:.6g}, {:.6g}, {:.6g}] m, u v w [{:.6g}, ", last.position_ned_m.x(),
                                    last.position_ned_m.y(), last.position_ned_m.z(), last.nu(0))),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("thrust nan N"), std::string::npos) << what;
  }
  EXPECT_EQ(sim.state().nu, good_nu);
  EXPECT_DOUBLE_EQ(sim.state().time_s, 0.03);

  // Finite but absurd: a thrust no vehicle has is a runaway motion within a step or two.
  setpoints.thrust_N = 1e30;
  EXPECT_THROW(sim.step(setpoints), DivergedError);
  setpoints.thrust_N = 10.0;
  setpoints.fin_angles_rad[0] = std::numeric_limits<double>::quiet_NaN();
  try {
    VehicleSimulation fresh(c.vehicle, c.environment);
    fresh.reset(start);
    fresh.step(setpoints);
    FAIL() << "a NaN fin angle was stepped";
  } catch (const DivergedError& e) {
    EXPECT_EQ(e.step(), 1);
  }
  InitialCondition nowhere = start;
  nowhere.position_ned_m.z() = std::nan("");
  EXPECT_THROW(sim.reset(nowhere), std::invalid_argument);
}

// A step's inputs are that step's: a leak weighs only while it is handed in, and a new
// current changes the water, not the motion over ground.
TEST(VehicleSimulation, StepInputsHoldForTheirStepOnly) {
  const auto& c = test::lauv_4fin();
  VehicleSimulation leaking(c.vehicle, c.environment), dried(c.vehicle, c.environment), dry(c.vehicle, c.environment);
  for (auto* sim : {&leaking, &dried, &dry}) sim->reset({Vector3(0, 0, 20), {}, Vector6::Zero()});
  StepInputs leak;
  leak.at_start.fin_angles_rad = {0, 0, 0, 0};
  leak.leak_weight_N = 200.0;
  StepInputs none;
  none.at_start.fin_angles_rad = {0, 0, 0, 0};
  leaking.step(leak);
  dried.step(leak);
  dry.step(none);
  EXPECT_GT(leaking.state().nu_dot(2), dry.state().nu_dot(2) + 0.5);  // 200 N on ~180 kg (with added mass)
  leaking.step(leak);
  dried.step(none);
  dry.step(none);
  EXPECT_GT(leaking.state().nu_dot(2), dried.state().nu_dot(2) + 0.5);
  EXPECT_NEAR(dried.state().nu_dot(2), dry.state().nu_dot(2), 0.05);

  StepInputs current = none;
  current.current_ned_m_s = Vector3(0.5, 0, 0);
  const Vector3 over_ground = dry.state().velocity_over_ground_ned_m_s;
  dry.step(current);
  EXPECT_EQ(dry.current_ned(), Vector3(0.5, 0, 0));
  // One 10 ms step changes the motion over ground by little; u, relative to the water, by the current.
  EXPECT_LT((dry.state().velocity_over_ground_ned_m_s - over_ground).norm(), 0.05);
  EXPECT_NEAR(dry.state().nu(0), over_ground.x() - 0.5, 0.05);
  dry.step(none);  // the water of the step is what the step is given
  EXPECT_EQ(dry.current_ned(), Vector3::Zero());
}

}  // namespace
}  // namespace lauv::sim
