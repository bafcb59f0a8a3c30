// Two vehicles in one world in virtual time, each flown by its own on-board demo controller
// (the controller of lauv-onboard-demo, through a bus-like sensor path with its own noise
// seed): far apart, each flies exactly (bit for bit) the trajectory it flies alone, and each
// mission completes; the world adds nothing by itself.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <vector>

#include "controller.h"
#include "random.h"
#include "vehicle_fixture.h"
#include "world_simulation.h"

namespace lauv::onboard {
namespace {

// One vehicle's on-board side: AHRS at 50 Hz with noise, depth at 10 Hz in 1 cm steps, the
// controller at 20 Hz, commands two control periods late (as in closed_loop_test.cpp).
class OnboardSide {
 public:
  OnboardSide(const MissionPlan& plan, std::uint64_t seed) : mission_(plan, ControlGains{}), noise_(seed) {
    setpoints_.fin_angles_rad = {0.0, 0.0, 0.0, 0.0};
  }
  // Before physics step `step`: what the controller commands from what it sensed.
  const sim::ActuatorSetpoints& before_step(long step, const sim::VehicleState& s) {
    if (step % 2 == 0) {
      sensed_.roll_rad = s.euler.phi_rad + 0.0017 * noise_.normal();
      sensed_.pitch_rad = s.euler.theta_rad + 0.0017 * noise_.normal();
      sensed_.heading_rad = s.euler.psi_rad + 0.0017 * noise_.normal();
      sensed_.roll_rate_rad_s = s.nu(3) + 0.0015 * noise_.normal();
      sensed_.pitch_rate_rad_s = s.nu(4) + 0.0015 * noise_.normal();
      sensed_.yaw_rate_rad_s = s.nu(5) + 0.0015 * noise_.normal();
    }
    if (step % 10 == 0) sensed_.depth_m = 0.01 * std::round(s.position_ned_m.z() / 0.01);
    sensed_.time_s = s.time_s;
    if (step % 5 == 0 && !mission_.completed()) {
      pending_.push_back(mission_.update(sensed_));
      if (pending_.size() > 2) {
        const ControlOutput& out = pending_.front();
        setpoints_.propeller_rpm = out.thruster_enabled ? out.rpm : 0.0;
        setpoints_.fin_angles_rad.assign(out.fin_angles_rad.begin(), out.fin_angles_rad.end());
        pending_.pop_front();
      }
    }
    return setpoints_;
  }
  const MissionController& mission() const { return mission_; }

 private:
  MissionController mission_;
  sim::Random noise_;
  Measurements sensed_;
  std::deque<ControlOutput> pending_;
  sim::ActuatorSetpoints setpoints_;
};

TEST(WorldClosedLoop, TwoControllersFarApartFlyExactlyTheirOwnMissions) {
  const auto& c = test::lauv_4fin();
  MissionPlan second_plan;
  second_plan.first_heading_deg = 200.0;  // the other vehicle flies another mission
  second_plan.second_heading_deg = 290.0;
  second_plan.depth_m = 4.0;
  const sim::InitialCondition start_a = c.initial;
  sim::InitialCondition start_b = c.initial;
  start_b.position_ned_m.y() += 500.0;

  sim::WorldSimulation world(c.environment, c.step_s);
  world.add_vehicle(c.vehicle, c.environment, start_a);
  world.add_vehicle(c.vehicle, c.environment, start_b);
  OnboardSide world_a(MissionPlan{}, 7), world_b(second_plan, 8);
  sim::VehicleSimulation alone_a(c.vehicle, c.environment, c.step_s), alone_b(c.vehicle, c.environment, c.step_s);
  alone_a.reset(start_a);
  alone_b.reset(start_b);
  OnboardSide own_a(MissionPlan{}, 7), own_b(second_plan, 8);

  long diverging_steps = 0;
  for (long step = 0; step < 25000 && !(world_a.mission().completed() && world_b.mission().completed()); ++step) {
    const std::vector<sim::ActuatorSetpoints> commands = {world_a.before_step(step, world.vehicle(0).state()),
                                                          world_b.before_step(step, world.vehicle(1).state())};
    EXPECT_TRUE(world.step(commands).empty());
    alone_a.step(own_a.before_step(step, alone_a.state()));
    alone_b.step(own_b.before_step(step, alone_b.state()));
    for (int i = 0; i < 3; ++i) {
      diverging_steps += world.vehicle(0).state().position_ned_m(i) != alone_a.state().position_ned_m(i) ? 1 : 0;
      diverging_steps += world.vehicle(1).state().position_ned_m(i) != alone_b.state().position_ned_m(i) ? 1 : 0;
    }
  }
  EXPECT_EQ(diverging_steps, 0);
  EXPECT_TRUE(world_a.mission().completed());
  EXPECT_TRUE(world_b.mission().completed());
  // Each flew its own legs: depth and heading held in steady state.
  for (const auto* m : {&world_a.mission(), &world_b.mission()}) {
    for (const auto& leg : m->leg_metrics()) {
      EXPECT_TRUE(leg.leg_finished) << leg.name;
      EXPECT_LT(leg.depth_error_max_m, 0.3) << leg.name;
      EXPECT_LT(leg.heading_error_max_deg, 5.0) << leg.name;
    }
  }
  // And they went different ways (the test is not two copies of one run).
  EXPECT_GT((world.vehicle(0).state().position_ned_m - world.vehicle(1).state().position_ned_m).norm(), 100.0);
}

}  // namespace
}  // namespace lauv::onboard
