// The LAUV's own roll loop (a stand-in of DUNE's Attitude + Allocator + SCRTv4 driver with the
// gains of etc/lauv-xplore-1.ini) flying the 6-DOF model through the SCRTv4 twin's bytes, in
// virtual time: 20 Hz control on EstimatedState, SERVO_SET sent only after each STATE frame
// (10 Hz, the newest command held between), the servos' slew and stops. Straight and level
// at 1.0, 1.5 and 2.0 m/s with the propeller's reaction torque on.
// With the paper's lumped lift the loop limit-cycles as it did with the real DUNE (+-38 deg
// at 1.5 m/s, peaks near 90 deg at 2.0 m/s). Each fin's lift from its own flow damps roll
// (zeta 0.57 -> 1.9 at 1.5 m/s) and settles the loop at 1.0 m/s, but at 1.5 and 2.0 m/s it
// only shrinks the cycle: the sampled derivative term (Kd = 0.3 rad of fin per rad/s, fins
// updated every T = 0.1 s) is stable only while the roll inertia exceeds about
// Kd * B * T / 2, B the fins' roll moment per radian (4 C u^2 r_f = 9.5 N m/rad at 1.5 m/s),
// i.e. 0.14-0.25 kg m^2 against the paper's I_x - K_pdot = 0.04. The last test shows that
// mechanism: with a roll inertia of 0.14 kg m^2, local_flow settles at every speed while the
// lumped lift still cycles at 2.0 m/s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numbers>

#include "dune_autopilot_standin.h"
#include "scrtv4_twin.h"
#include "timed_queue.h"
#include "vehicle_fixture.h"
#include "vehicle_simulation.h"

namespace lauv::test {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kBitsPerByte = 10.0;  // 8N1
constexpr double kBaud = 115200.0;

// The line to the driver: the MCU's frames leave when their step comes, one after the other at the baud rate.
struct StateFrames : shim::TwinOutput, shim::SerialOutput, shim::EventSink {
  std::deque<double> arrivals_s;  // when each STATE frame's last byte reaches the driver
  double line_free_s = 0.0;
  void send(double t_send_s, shim::SerialBlock block) override { held.push(t_send_s, std::move(block)); }
  std::size_t discard_unsent() override {
    held.clear();
    return 0;
  }
  void release_before(double t_end_s) {
    held.pop_before(t_end_s, [this](double t_send_s, const shim::SerialBlock& block) {
      const std::size_t n = block.bytes.size();
      const double start = std::max(t_send_s, line_free_s);
      line_free_s = start + static_cast<double>(n) * kBitsPerByte / kBaud;
      if (n > 2 && block.bytes[0] == 0x2A && block.bytes[2] == shim::Scrtv4Twin::kCmdState) arrivals_s.push_back(line_free_s);
    });
  }
  shim::TimedQueue<shim::SerialBlock> held;
  void event(double, const std::string&, const std::string&, const std::string&) override {}
  void set_setpoints(const shim::SetpointChange& change, double) override { shim::apply(change, *setpoints); }
  sim::ActuatorSetpoints* setpoints = nullptr;  // the fins the servo MCU commands
};

struct RollRun {
  double max_abs_roll_settled_deg = 0.0;   // last 20 s
  double max_abs_roll_deg = 0.0;           // whole run
  double roll_std_settled_deg = 0.0;
  double max_abs_fin_settled_deg = 0.0;
  int roll_saturations = 0;                // controls where the roll command hit its limit
  double mean_u_m_s = 0.0;
  double depth_error_max_m = 0.0;
  int state_frames = 0;
};

double rpm_for_speed(const sim::VehicleParams& v, double u) {
  // Straight, level flight: X_prop = -X_u u - X_u|u| u^2 (the trim's surge balance, close
  // enough to hold the speed within a few cm/s); invert X_prop = k2 n^2 + k1 n.
  const double thrust = -v.linear_damping.X_u * u - v.quadratic_damping.X_uu * u * u;
  const double k2 = v.propeller.thrust_k2_N_per_rpm2, k1 = v.propeller.thrust_k1_N_per_rpm;
  return (-k1 + std::sqrt(k1 * k1 + 4 * k2 * thrust)) / (2 * k2);
}

// total_roll_inertia_kgm2 > 0: a what-if roll inertia (I_x - K_pdot), through K_pdot.
RollRun fly_straight(sim::FinLiftModel model, double speed_m_s, double total_roll_inertia_kgm2 = 0.0,
                     double duration_s = 60.0) {
  const auto& c = lauv_4fin();
  sim::VehicleParams vehicle = c.vehicle;
  vehicle.fin_lift_model = model;
  if (total_roll_inertia_kgm2 > 0.0) vehicle.added_mass.K_pdot_kgm2 = vehicle.rigid_body.I_x_kgm2 - total_roll_inertia_kgm2;
  sim::VehicleSimulation sim(vehicle, c.environment, c.step_s);
  sim::InitialCondition start;
  start.position_ned_m = sim::Vector3(0, 0, 5.0);
  start.nu(0) = speed_m_s;
  sim.reset(start);

  shim::Scrtv4Params scrt_params;
  StateFrames line;
  shim::Scrtv4Twin scrt(scrt_params, 7, &line);
  dune::AttitudeController attitude{dune::AttitudeGains{}};
  attitude.set_references(5.0, 0.0);
  dune::FinAllocator allocator{dune::AllocatorParams{}};
  const dune::ServoConversion conversion;

  sim::ActuatorSetpoints setpoints;
  setpoints.fin_angles_rad.assign(4, 0.0);
  setpoints.propeller_rpm = rpm_for_speed(vehicle, speed_m_s);
  line.setpoints = &setpoints;
  scrt.set_setpoint_output(&line);
  scrt.set_output(&line);
  std::vector<std::uint8_t> queued;  // SERVO_SET frames waiting for the next STATE frame

  const double dt = c.step_s;
  const long steps = std::lround(duration_s / dt);
  const long control_every = std::lround(0.05 / dt);
  const double settled_from_s = duration_s - 20.0;
  RollRun run;
  double roll_sum = 0, roll_sq = 0, u_sum = 0;
  long settled_samples = 0;
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const sim::VehicleState& s = sim.state();
    shim::DeviceWorld world{s, sim.actuators(), setpoints, c.environment};
    if (k == 30) {  // after the servo MCU's boot: DUNE's last start-up step, STATE at 10 Hz
      const auto frame = dune::state_stream_request(10);
      scrt.receive(frame.data(), frame.size(), t, world);
    }
    if (k % control_every == 0) {
      dune::EstimatedState e;
      e.phi_rad = s.euler.phi_rad;
      e.theta_rad = s.euler.theta_rad;
      e.psi_rad = s.euler.psi_rad;
      e.p_rad_s = s.nu(3);
      e.q_rad_s = s.nu(4);
      e.r_rad_s = s.nu(5);
      e.u_m_s = s.nu(0);
      e.v_m_s = s.nu(1);
      e.w_m_s = s.nu(2);
      e.depth_m = s.position_ned_m.z();
      const dune::DesiredControl control = attitude.step(0.05, e);
      const auto fins = allocator.allocate(control, 0.05);
      if (t > 1.0 && (control.roll_saturated || allocator.roll_limited())) ++run.roll_saturations;
      for (int i = 0; i < 4; ++i) {
        const auto frame = dune::servo_set_frame(i, conversion.demand(i, fins[static_cast<std::size_t>(i)]));
        queued.insert(queued.end(), frame.begin(), frame.end());
      }
    }
    // The driver wakes on each STATE frame and sends what is queued.
    while (!line.arrivals_s.empty() && line.arrivals_s.front() <= t + 1e-12) {
      line.arrivals_s.pop_front();
      ++run.state_frames;
      if (!queued.empty()) scrt.receive(queued.data(), queued.size(), t, world);
      queued.clear();
    }
    if (scrt.next_deadline_s() < t + dt) scrt.advance(t, dt, world);
    line.release_before(t + dt);
    sim.step(setpoints);

    const double roll_deg = std::abs(sim.state().euler.phi_rad) / kDeg;
    run.max_abs_roll_deg = std::max(run.max_abs_roll_deg, roll_deg);
    if (t >= settled_from_s) {
      run.max_abs_roll_settled_deg = std::max(run.max_abs_roll_settled_deg, roll_deg);
      roll_sum += sim.state().euler.phi_rad / kDeg;
      roll_sq += std::pow(sim.state().euler.phi_rad / kDeg, 2);
      u_sum += sim.state().nu(0);
      ++settled_samples;
      for (double f : sim.actuators().fin_angles_rad)
        run.max_abs_fin_settled_deg = std::max(run.max_abs_fin_settled_deg, std::abs(f) / kDeg);
      run.depth_error_max_m = std::max(run.depth_error_max_m, std::abs(sim.state().position_ned_m.z() - 5.0));
    }
  }
  const double n = static_cast<double>(settled_samples);
  run.roll_std_settled_deg = std::sqrt(std::max(0.0, roll_sq / n - std::pow(roll_sum / n, 2)));
  run.mean_u_m_s = u_sum / n;
  return run;
}

void report(const char* model, double u, const RollRun& r) {
  std::printf("%-10s u=%.1f: roll max %.2f deg (settled %.2f, std %.2f), fins settled max %.1f deg, "
              "roll saturations %d, mean u %.3f m/s, depth error max %.2f m, STATE frames %d\n",
              model, u, r.max_abs_roll_deg, r.max_abs_roll_settled_deg, r.roll_std_settled_deg,
              r.max_abs_fin_settled_deg, r.roll_saturations, r.mean_u_m_s, r.depth_error_max_m, r.state_frames);
}

TEST(DuneRollLoop, PaperLiftLimitCyclesAsTheRealAutopilotDidAboveOneMetrePerSecond) {
  for (double u : {1.5, 2.0}) {
    const RollRun r = fly_straight(sim::FinLiftModel::kPaper, u);
    report("paper", u, r);
    EXPECT_NEAR(r.state_frames, 10 * 60 - 3, 5);  // the driver's cadence really was 10 Hz
    EXPECT_GT(r.max_abs_roll_settled_deg, 30.0) << u;
    EXPECT_GT(r.roll_std_settled_deg, 10.0) << u;
    EXPECT_GT(r.roll_saturations, 500) << u;  // of 1200 control steps
    EXPECT_NEAR(r.max_abs_fin_settled_deg, 25.0, 0.01) << u;  // the fins hit the stops
  }
}

TEST(DuneRollLoop, LocalFlowSettlesAtOneMetrePerSecondAndShrinksTheCycleAbove) {
  const RollRun slow = fly_straight(sim::FinLiftModel::kLocalFlow, 1.0);
  report("local_flow", 1.0, slow);
  EXPECT_NEAR(slow.mean_u_m_s, 1.0, 0.02);
  EXPECT_LT(slow.max_abs_roll_settled_deg, 5.0);
  EXPECT_EQ(slow.roll_saturations, 0);
  EXPECT_LT(slow.depth_error_max_m, 0.1);
  for (double u : {1.5, 2.0}) {
    const RollRun local = fly_straight(sim::FinLiftModel::kLocalFlow, u);
    const RollRun paper = fly_straight(sim::FinLiftModel::kPaper, u);
    report("local_flow", u, local);
    EXPECT_LT(local.roll_std_settled_deg, 0.5 * paper.roll_std_settled_deg) << u;
    EXPECT_LT(local.max_abs_roll_settled_deg, 0.6 * paper.max_abs_roll_settled_deg) << u;
  }
}

TEST(DuneRollLoop, WithARollInertiaAboveTheSampledLoopsBoundLocalFlowSettlesAtEverySpeed) {
  constexpr double kRollInertia = 0.14;  // kg m^2: Kd B T / 2 at 1.5 m/s (a what-if, not the paper's 0.04)
  for (double u : {1.0, 1.5, 2.0}) {
    const RollRun local = fly_straight(sim::FinLiftModel::kLocalFlow, u, kRollInertia);
    report("local_flow I=0.14", u, local);
    EXPECT_LT(local.max_abs_roll_settled_deg, 5.0) << u;
    EXPECT_EQ(local.roll_saturations, 0) << u;
  }
  // The lumped lift, without the fins' roll damping, still cycles at 2.0 m/s.
  const RollRun paper = fly_straight(sim::FinLiftModel::kPaper, 2.0, kRollInertia);
  report("paper I=0.14", 2.0, paper);
  EXPECT_GT(paper.max_abs_roll_settled_deg, 10.0);
}

}  // namespace
}  // namespace lauv::test
