// The on-board controller flying the default mission on the full 6-DOF model in virtual
// time: 20 Hz control, 100 Hz physics. This is where the demo's gains are tuned. First on
// truth (the spec), then through a sensor path like the bus gives it (AHRS at 50 Hz with
// noise, depth at 10 Hz in 1 cm steps, commands two control periods late) for margin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>

#include "actuation.h"
#include "controller.h"
#include "random.h"
#include "vehicle_fixture.h"
#include "vehicle_simulation.h"

namespace lauv::onboard {
namespace {

struct SensorPath {
  bool like_the_bus = false;
  double ahrs_period_s = 0.02;      // AHRS_Euler / AHRS_Rates cycle
  double depth_period_s = 0.1;      // DEPTH_Data cycle
  double depth_quantum_m = 0.01;    // DEPTH_Data.Depth resolution
  double euler_noise_rad = 0.0017;  // config/lauv.yaml's AHRS
  double rate_noise_rad_s = 0.0015;
  int command_delay_controls = 2;   // 100 ms: sensor age, bus, the daemon's step (200 ms still passes)
};

struct MissionRun {
  bool completed = false;
  double completion_time_s = 0.0;
  double final_depth_m = 0.0;
  double max_abs_roll_deg = 0.0;
  double max_depth_m = 0.0;
  std::vector<LegMetrics> legs;
};

Measurements truth(const sim::VehicleState& state) {
  Measurements m;
  m.time_s = state.time_s;
  m.depth_m = state.position_ned_m.z();
  m.roll_rad = state.euler.phi_rad;
  m.pitch_rad = state.euler.theta_rad;
  m.heading_rad = state.euler.psi_rad;
  m.roll_rate_rad_s = state.nu(3);
  m.pitch_rate_rad_s = state.nu(4);
  m.yaw_rate_rad_s = state.nu(5);
  return m;
}

MissionRun fly(const MissionPlan& plan, const ControlGains& gains, const SensorPath& path, double time_limit_s) {
  const auto& c = test::lauv_4fin();
  sim::VehicleSimulation sim(c.vehicle, c.environment, c.step_s);
  sim.reset(c.initial);
  MissionController mission(plan, gains);
  sim::Random noise(42);
  const auto every = [&](double period_s) { return std::max(1L, std::lround(period_s / c.step_s)); };
  const long control_steps = every(0.05);  // 20 Hz
  Measurements sensed = truth(sim.state());
  std::deque<ControlOutput> pending;  // commands on their way to the actuators
  sim::ActuatorSetpoints setpoints;
  setpoints.fin_angles_rad = {0.0, 0.0, 0.0, 0.0};
  MissionRun run;
  const long total_steps = std::lround(time_limit_s / c.step_s);
  for (long step = 0; step < total_steps; ++step) {
    const auto& state = sim.state();
    const Measurements exact = truth(state);
    if (!path.like_the_bus) {
      sensed = exact;
    } else {
      if (step % every(path.ahrs_period_s) == 0) {
        sensed.roll_rad = exact.roll_rad + path.euler_noise_rad * noise.normal();
        sensed.pitch_rad = exact.pitch_rad + path.euler_noise_rad * noise.normal();
        sensed.heading_rad = exact.heading_rad + path.euler_noise_rad * noise.normal();
        sensed.roll_rate_rad_s = exact.roll_rate_rad_s + path.rate_noise_rad_s * noise.normal();
        sensed.pitch_rate_rad_s = exact.pitch_rate_rad_s + path.rate_noise_rad_s * noise.normal();
        sensed.yaw_rate_rad_s = exact.yaw_rate_rad_s + path.rate_noise_rad_s * noise.normal();
      }
      if (step % every(path.depth_period_s) == 0)
        sensed.depth_m = path.depth_quantum_m * std::round(exact.depth_m / path.depth_quantum_m);
      sensed.time_s = exact.time_s;
    }
    if (step % control_steps == 0) {
      pending.push_back(mission.update(sensed));
      if (mission.completed()) {
        run.completed = true;
        run.completion_time_s = mission.mission_time_s();
        run.final_depth_m = exact.depth_m;
        break;
      }
      const int delay = path.like_the_bus ? path.command_delay_controls : 0;
      if (static_cast<int>(pending.size()) > delay) {
        const ControlOutput& out = pending.front();
        setpoints.propeller_rpm = out.thruster_enabled ? out.rpm : 0.0;
        setpoints.fin_angles_rad.assign(out.fin_angles_rad.begin(), out.fin_angles_rad.end());
        pending.pop_front();
      }
    }
    run.max_abs_roll_deg = std::max(run.max_abs_roll_deg, std::abs(rad_to_deg(exact.roll_rad)));
    run.max_depth_m = std::max(run.max_depth_m, exact.depth_m);
    sim.step(setpoints);
  }
  run.legs = mission.leg_metrics();
  return run;
}

void expect_mission_met_the_spec(const MissionRun& run, const MissionPlan& plan) {
  for (const auto& leg : run.legs) {
    std::printf("leg %-5s (%5.1f..%5.1f s, %zu samples): |depth error| mean %.3f max %.3f m, "
                "|heading error| mean %.2f max %.2f deg\n",
                leg.name.c_str(), leg.window_start_s, leg.window_end_s, leg.samples, leg.depth_error_mean_m(),
                leg.depth_error_max_m, leg.heading_error_mean_deg(), leg.heading_error_max_deg);
    EXPECT_TRUE(leg.leg_finished) << leg.name;
    EXPECT_GE(leg.samples, 590u) << leg.name;  // 30 s at 20 Hz
    EXPECT_LT(leg.depth_error_max_m, 0.3) << leg.name;
    EXPECT_LT(leg.heading_error_max_deg, 5.0) << leg.name;
  }
  std::printf("max |roll| %.2f deg, max depth %.2f m, completed %d at %.1f s (depth then %.2f m)\n",
              run.max_abs_roll_deg, run.max_depth_m, run.completed, run.completion_time_s, run.final_depth_m);
  EXPECT_LT(run.max_abs_roll_deg, 5.0);
  EXPECT_TRUE(run.completed);
  EXPECT_LT(run.final_depth_m, plan.surfaced_depth_m);
  EXPECT_LT(run.completion_time_s, 2.0 * plan.leg_duration_s + 30.0);  // surfacing takes seconds, not minutes
}

TEST(ClosedLoop, DefaultMissionOnTruthHoldsDepthHeadingAndRollThenSurfaces) {
  const MissionPlan plan;  // 3 m, 1.5 m/s, 45 deg for 60 s, 135 deg for 60 s, surface
  expect_mission_met_the_spec(fly(plan, ControlGains{}, SensorPath{}, 250.0), plan);
}

TEST(ClosedLoop, DefaultMissionThroughBusLikeSensorsAndLatency) {
  const MissionPlan plan;
  expect_mission_met_the_spec(fly(plan, ControlGains{}, SensorPath{.like_the_bus = true}, 250.0), plan);
}

TEST(ClosedLoop, SlowerDeeperMissionWithAWrappingTurn) {
  MissionPlan plan;
  plan.depth_m = 5.0;
  plan.speed_m_s = 1.0;
  plan.first_heading_deg = 330.0;
  plan.second_heading_deg = 20.0;  // through north
  plan.leg_duration_s = 90.0;      // the slow dive to 5 m takes half a minute
  expect_mission_met_the_spec(fly(plan, ControlGains{}, SensorPath{.like_the_bus = true}, 250.0), plan);
}

}  // namespace
}  // namespace lauv::onboard
