#include "world_simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "vehicle_fixture.h"

namespace lauv::sim {
namespace {

ActuatorSetpoints cruise(double thrust_N, double rudder_rad) {
  ActuatorSetpoints s;
  s.thrust_N = thrust_N;
  s.fin_angles_rad = {rudder_rad, 0.05, rudder_rad, -0.05};
  return s;
}

// The world adds nothing by itself: far apart, each vehicle moves exactly (bit for bit) as
// it does alone.
TEST(WorldSimulation, FarApartVehiclesMoveExactlyAsAlone) {
  const auto c = test::lauv_4fin();
  const InitialCondition a{Vector3(0, 0, 5), {0.0, 0.0, 0.3}, Vector6::Zero()};
  const InitialCondition b{Vector3(500, -200, 8), {0.1, 0.0, 2.0}, Vector6::Zero()};
  WorldSimulation world(c.environment, 0.01);
  world.add_vehicle(c.vehicle, c.environment, a);
  world.add_vehicle(c.vehicle, c.environment, b);
  VehicleSimulation alone_a(c.vehicle, c.environment), alone_b(c.vehicle, c.environment);
  alone_a.reset(a);
  alone_b.reset(b);
  const std::vector<ActuatorSetpoints> setpoints = {cruise(12.0, 0.1), cruise(8.0, -0.2)};
  for (int k = 0; k < 3000; ++k) {
    EXPECT_TRUE(world.step(setpoints).empty());
    alone_a.step(setpoints[0]);
    alone_b.step(setpoints[1]);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(world.vehicle(0).state().position_ned_m(i), alone_a.state().position_ned_m(i));
    EXPECT_EQ(world.vehicle(1).state().position_ned_m(i), alone_b.state().position_ned_m(i));
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(world.vehicle(0).state().nu(i), alone_a.state().nu(i));
    EXPECT_EQ(world.vehicle(1).state().nu_dot(i), alone_b.state().nu_dot(i));
  }
  EXPECT_GT(alone_a.state().position_ned_m.head<2>().norm(), 20.0);  // they did go somewhere
}

// Head on at the same depth: the hulls touch (a contact between the two), do not pass
// through each other, and both feel the knock as a surge deceleration far beyond what the
// water gives.
TEST(WorldSimulation, VehiclesOnACollisionCourseTouch) {
  const auto c = test::lauv_4fin();
  WorldSimulation world(c.environment, 0.01);
  Vector6 cruising = Vector6::Zero();
  cruising(0) = 1.5;
  world.add_vehicle(c.vehicle, c.environment, {Vector3(0, 0, 10), {0, 0, 0}, cruising});
  world.add_vehicle(c.vehicle, c.environment, {Vector3(6, 0, 10), {0, 0, M_PI}, cruising});
  ActuatorSetpoints straight;  // fins at zero: both run straight at each other
  straight.thrust_N = 10.0;
  const std::vector<ActuatorSetpoints> setpoints = {straight, straight};
  int contact_steps = 0;
  bool both_felt_it = false;
  double distance_at_first_contact_m = 0.0, surge_before_m_s = 0.0, min_surge_after_m_s = 1e9;
  double min_surge_accel_a = 0.0, min_surge_accel_b = 0.0;
  for (int k = 0; k < 600; ++k) {
    const auto& contacts = world.step(setpoints);
    for (const auto& contact : contacts) {
      EXPECT_EQ(contact.body_a, 0);
      EXPECT_EQ(contact.body_b, 1);
      EXPECT_NEAR(contact.position_ned_m.z(), 10.0, 0.2);
    }
    const VehicleState& a0 = world.vehicle(0).state();
    if (!contacts.empty() && contact_steps == 0) {
      distance_at_first_contact_m = (a0.position_ned_m - world.vehicle(1).state().position_ned_m).norm();
      surge_before_m_s = a0.nu(0) - a0.nu_dot(0) * 0.01;
    }
    contact_steps += contacts.empty() ? 0 : 1;
    if (contact_steps > 0) min_surge_after_m_s = std::min(min_surge_after_m_s, a0.nu(0));
    const VehicleState& a = world.vehicle(0).state();
    const VehicleState& b = world.vehicle(1).state();
    EXPECT_EQ(a.vehicle_contact, !contacts.empty());
    EXPECT_EQ(b.vehicle_contact, !contacts.empty());
    both_felt_it |= a.vehicle_contact && b.vehicle_contact;
    min_surge_accel_a = std::min(min_surge_accel_a, a.nu_dot(0));
    min_surge_accel_b = std::min(min_surge_accel_b, b.nu_dot(0));
  }
  EXPECT_GT(contact_steps, 0);
  EXPECT_TRUE(both_felt_it);
  // Nose to nose: each hull reaches 0.54 m ahead of its CB.
  EXPECT_NEAR(distance_at_first_contact_m, 1.08, 0.03);
  EXPECT_LT(min_surge_accel_a, -5.0);
  EXPECT_LT(min_surge_accel_b, -5.0);
  // The knock took most of the speed (bounce 0.3: back to -0.3 of it at most).
  EXPECT_LT(min_surge_after_m_s, 0.5 * surge_before_m_s);
}

TEST(WorldSimulation, RefusesAStepBeforeEveryVehicleBegan) {
  const auto c = test::lauv_4fin();
  WorldSimulation world(c.environment, 0.01);
  world.add_vehicle(c.vehicle, c.environment, {});
  world.add_vehicle(c.vehicle, c.environment, {Vector3(10, 0, 0), {}, Vector6::Zero()});
  world.begin_vehicle_step(0, StepInputs{});
  EXPECT_THROW(world.begin_vehicle_step(0, StepInputs{}), std::logic_error);
  EXPECT_THROW(world.finish_step(), std::logic_error);
  world.begin_vehicle_step(1, StepInputs{});
  EXPECT_NO_THROW(world.finish_step());
  const std::vector<ActuatorSetpoints> one = {ActuatorSetpoints{}};
  EXPECT_THROW(world.step(one), std::invalid_argument);
}

}  // namespace
}  // namespace lauv::sim
