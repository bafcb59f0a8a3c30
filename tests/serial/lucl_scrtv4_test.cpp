// SCRTv4 servo controller twin: every test vector of scrtv4.md, the driver's requests of
// the captures (sections B, C), SERVO_SET <-> fin angles, the STATE stream and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lucl_test_harness.h"
#include "scrtv4_twin.h"

namespace lauv::test::lucl_test {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kDir[4] = {-1, +1, -1, +1};  // DUNE's Servo Directions on the LAUV

shim::Scrtv4Params quiet_params() {
  shim::Scrtv4Params p;
  p.current_noise_mA = 0;
  p.state_timer_jitter_s = 0;
  return p;
}

struct Scrt {
  explicit Scrt(shim::Scrtv4Params p = quiet_params(), double t0_s = 1.0)
      : params(p), twin(params, 42, &events), bench(twin, lucl_world(), t0_s) {}
  shim::Scrtv4Params params;
  RecordingSink events;
  shim::Scrtv4Twin twin;
  Bench bench;
  std::vector<CheckedFrame> frames_since(std::size_t mark) const {
    std::string problem;
    auto f = strict_frames(bench.sink.bytes_since(mark), &problem);
    EXPECT_EQ(problem, "");
    return f;
  }
  std::vector<Written> state_writes_since(std::size_t mark) const {
    std::vector<Written> out;
    for (std::size_t i = mark; i < bench.sink.writes.size(); ++i)
      if (bench.sink.writes[i].bytes[2] == 0x01) out.push_back(bench.sink.writes[i]);
    return out;
  }
};

// DUNE's conversions (scrtv4.md, Physical conversions), written out independently.
int dune_demand(double theta_rad, int servo, double e_minus = 40, double e_plus = 40, int r = 200) {
  const double dev_deg = std::clamp(kDir[servo] * theta_rad / kDeg, -e_minus, e_plus);
  const double d = std::round((dev_deg + e_minus) * r / (e_minus + e_plus));  // half away from zero
  return std::min(static_cast<int>(d), r);
}
double dune_angle_rad(int position_deg, int servo, double e_minus = 40) { return (position_deg - e_minus) * kDeg * kDir[servo]; }
Bytes servo_set(int servo, int demand) {
  return shim::lucl::encode_frame(0x09, Bytes{static_cast<std::uint8_t>(servo), static_cast<std::uint8_t>(demand)});
}
int field(const Bytes& state_frame, int servo, int offset) {
  const std::size_t i = 3 + 12 * static_cast<std::size_t>(servo) + static_cast<std::size_t>(offset);
  return state_frame[i] | (state_frame[i + 1] << 8);
}
int position_of(const Bytes& state_frame, int servo) { return field(state_frame, servo, 4); }
int current_mA_of(const Bytes& state_frame, int servo) { return field(state_frame, servo, 10); }

const Bytes kCentredBlock = hex("64 00 DC 05 28 00 00 02 28 00 78 00");
Bytes centred_state() {
  return concat({hex("2A 31 01"), kCentredBlock, kCentredBlock, kCentredBlock, kCentredBlock, hex("9A")});
}

// ---- scrtv4.md test vectors ------------------------------------------------------------

TEST(Scrtv4Vectors, V1V2V3_StopStreamThenFuses) {
  Scrt s;
  // DUNE writes both in one go; rate 0 needs no reply, the fuses do.
  EXPECT_EQ(s.bench.exchange(concat({hex("2A 02 01 00 A9"), hex("2A 01 0C A7")})), hex("2A 02 0C 00 A4"));
  s.bench.run(2.0);
  EXPECT_TRUE(s.state_writes_since(0).empty()) << "no STATE stream before it is enabled";
}

TEST(Scrtv4Vectors, V4V5_ParamsCon) { EXPECT_EQ(Scrt().bench.exchange(hex("2A 01 02 A9")), hex("2A 08 02 32 00 20 4E 00 00 C8 B4")); }

TEST(Scrtv4Vectors, V6V7_ParamsEff) {
  EXPECT_EQ(Scrt().bench.exchange(hex("2A 01 04 AF")),
            hex("2A 2B 04 01 00 4C 04 4C 04 4C 04 4C 04 6C 07 6C 07 6C 07 6C 07 28 00 28 00 28 00 28 00 28 00 28 00 28 "
                "00 28 00 50 00 50 00 50 00 50 00 84"));
}

TEST(Scrtv4Vectors, V8_CentreAllFourWithoutReplies) {
  Scrt s;
  s.bench.world.setpoints.fin_angles_rad = {0.3, 0.3, 0.3, 0.3};
  const Bytes out = s.bench.exchange(hex("2A 03 09 00 64 C4 2A 03 09 01 64 C5 2A 03 09 02 64 C6 2A 03 09 03 64 C7"));
  EXPECT_TRUE(out.empty());
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(s.twin.demand(i), 100);
    EXPECT_NEAR(s.bench.world.setpoints.fin_angles_rad[i], 0.0, 1e-12);
  }
}

TEST(Scrtv4Vectors, V9V13_EnableGivesAStateAtOnceThenAt10Hz) {
  Scrt s;
  const double t = s.bench.now();
  const std::size_t mark = s.bench.sink.writes.size();
  s.bench.exchange(hex("2A 02 01 0A A3"));
  s.bench.run(1.0);
  const auto states = s.state_writes_since(mark);
  ASSERT_EQ(states.size(), 11u);
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_EQ(states[k].bytes, centred_state()) << k;
    EXPECT_NEAR(states[k].t_s, t + s.params.reply_latency_s + 0.1 * static_cast<double>(k), 1e-9) << k;
  }
  // DUNE's reading of vector 13: 0 rad and 0.120 A for every servo.
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(dune_angle_rad(position_of(states[0].bytes, i), i), 0.0, 1e-12);
    EXPECT_EQ(current_mA_of(states[0].bytes, i), 120);
  }
}

TEST(Scrtv4Vectors, V10V11V14_TenDegreesOnServos0And1) {
  Scrt s;
  s.bench.exchange(hex("2A 03 09 00 4B EB"));
  s.bench.exchange(hex("2A 03 09 01 7D DC"));
  // Servo 0 is mirrored: +10 deg for DUNE is -10 deg on the device, demand 75.
  EXPECT_EQ(s.twin.demand(0), 75);
  EXPECT_EQ(s.twin.demand(1), 125);
  EXPECT_NEAR(s.bench.world.setpoints.fin_angles_rad[0], 10 * kDeg, 1e-12);
  EXPECT_NEAR(s.bench.world.setpoints.fin_angles_rad[1], 10 * kDeg, 1e-12);
  s.bench.world.actuators.fin_angles_rad = s.bench.world.setpoints.fin_angles_rad;  // the fins got there
  const std::size_t mark = s.bench.sink.writes.size();
  s.bench.exchange(hex("2A 02 01 0A A3"));
  const auto states = s.state_writes_since(mark);
  ASSERT_EQ(states.size(), 1u);
  EXPECT_EQ(states[0].bytes, hex("2A 31 01 4B 00 78 05 1E 00 80 01 3C 00 B4 00 7D 00 40 06 32 00 80 02 3C 00 B4 00 64 00 "
                                 "DC 05 28 00 00 02 28 00 78 00 64 00 DC 05 28 00 00 02 28 00 78 00 B8"));
  EXPECT_NEAR(dune_angle_rad(position_of(states[0].bytes, 0), 0), 0.174533, 1e-6);
  EXPECT_NEAR(dune_angle_rad(position_of(states[0].bytes, 1), 1), 0.174533, 1e-6);
}

TEST(Scrtv4Vectors, V12_Servo2AtMinus25Degrees) {
  Scrt s;
  EXPECT_EQ(dune_demand(-25 * kDeg, 2), 163);
  EXPECT_TRUE(s.bench.exchange(hex("2A 03 09 02 A3 81")).empty());
  EXPECT_EQ(s.twin.demand(2), 163);
  // Demand 163 is +25.2 deg on the device (0.4 deg steps), -25.2 deg for DUNE and the model.
  EXPECT_NEAR(s.bench.world.setpoints.fin_angles_rad[2], -25.2 * kDeg, 1e-12);
}

TEST(Scrtv4Vectors, V15_ErrorReports) {
  Scrt s;
  EXPECT_EQ(s.bench.exchange(hex("2A 01 0C A8")), hex("2A 01 E5 CE")) << "invalid checksum";
  EXPECT_EQ(s.bench.exchange(hex("2A 01 03 A8")), hex("2A 01 E0 CB")) << "PARAMS_FAC: invalid command";
  EXPECT_EQ(s.twin.counters().bad_requests, 2u);
}

TEST(Scrtv4Vectors, V16_CorruptedFusesReplyIsRejectedAndNeverSent) {
  std::string problem;
  EXPECT_TRUE(strict_frames(hex("2A 02 0C 00 A5"), &problem).empty());
  EXPECT_EQ(problem, "at byte 0: bad checksum");
  Scrt s;
  for (int k = 0; k < 5; ++k) EXPECT_EQ(s.bench.exchange(hex("2A 01 0C A7")), hex("2A 02 0C 00 A4"));
  // The same bytes sent to the device are a bad request.
  EXPECT_EQ(s.bench.exchange(hex("2A 02 0C 00 A5")), hex("2A 01 E5 CE"));
}

// ---- Command handling ---------------------------------------------------------------------

TEST(Scrtv4Commands, ServoSetIsAcceptedAtAnyTimeAndClampedToR) {
  Scrt s(quiet_params(), 0.25);  // straight after boot, before any parameter was read
  EXPECT_TRUE(s.bench.exchange(servo_set(3, 250)).empty());
  EXPECT_EQ(s.twin.demand(3), 200);
  EXPECT_NEAR(s.bench.world.setpoints.fin_angles_rad[3], 40 * kDeg, 1e-12);
  EXPECT_EQ(s.twin.counters().bad_requests, 0u);
}

TEST(Scrtv4Commands, BadArguments) {
  Scrt s;
  EXPECT_EQ(s.bench.exchange(servo_set(4, 100)), hex("2A 01 E7 CC")) << "servo > 3";
  EXPECT_EQ(s.bench.exchange(shim::lucl::encode_frame(0x09, Bytes{1})), hex("2A 01 E7 CC"));
  EXPECT_EQ(s.bench.exchange(shim::lucl::encode_frame(0x02, Bytes{1})), hex("2A 01 E7 CC"));
  EXPECT_EQ(s.bench.exchange(shim::lucl::encode_frame(0x01, Bytes{3})), hex("2A 01 E7 CC")) << "rate 3";
  EXPECT_EQ(s.bench.exchange(shim::lucl::encode_frame(0x01, Bytes{})), hex("2A 01 E7 CC"));
  EXPECT_EQ(s.twin.state_rate_Hz(), 0.0);
  for (int cmd : {0x00, 0x05, 0x06, 0x07, 0x08, 0x0A, 0x0B, 0xFF})
    EXPECT_EQ(s.bench.exchange(shim::lucl::encode_frame(static_cast<std::uint8_t>(cmd))), hex("2A 01 E0 CB")) << cmd;
}

TEST(Scrtv4Commands, StreamRates) {
  Scrt s;
  s.bench.exchange(shim::lucl::encode_frame(0x01, Bytes{5}));  // 5 Hz
  std::size_t mark = s.bench.sink.writes.size();
  s.bench.run(1.0);
  auto states = s.state_writes_since(mark);
  ASSERT_EQ(states.size(), 5u);
  EXPECT_NEAR(states[1].t_s - states[0].t_s, 0.2, 1e-9);
  s.bench.exchange(hex("2A 02 01 0A A3"));  // 10 Hz
  mark = s.bench.sink.writes.size();
  s.bench.run(1.0);
  EXPECT_EQ(s.state_writes_since(mark).size(), 10u);
  EXPECT_EQ(s.bench.exchange(shim::lucl::encode_frame(0x01, Bytes{7})), hex("2A 01 E7 CC"));
  mark = s.bench.sink.writes.size();
  s.bench.run(1.0);
  EXPECT_EQ(s.state_writes_since(mark).size(), 10u) << "a rejected rate leaves the stream alone";
  s.bench.exchange(hex("2A 02 01 00 A9"));
  mark = s.bench.sink.writes.size();
  s.bench.run(1.0);
  EXPECT_TRUE(s.state_writes_since(mark).empty());
}

TEST(Scrtv4Commands, JitteredStreamStaysOnItsGrid) {
  shim::Scrtv4Params p = quiet_params();
  p.state_timer_jitter_s = 0.0005;
  Scrt s(p);
  const double t0 = s.bench.now() + p.reply_latency_s;
  s.bench.exchange(hex("2A 02 01 0A A3"));
  s.bench.run(60.0);
  const auto states = s.state_writes_since(0);
  ASSERT_EQ(states.size(), 601u);
  for (std::size_t k = 0; k < states.size(); ++k)
    EXPECT_NEAR(states[k].t_s, t0 + 0.1 * static_cast<double>(k), 0.0005 + 1e-9) << k;
}

TEST(Scrtv4Commands, StreamSurvivesADriverRestart) {
  Scrt s;
  s.bench.exchange(hex("2A 02 01 0A A3"));
  s.bench.run(1.0);
  s.bench.send(hex("2A 03 09"));  // the driver dies mid-frame: port closed, 5 s pause, reopen
  s.twin.on_port_reopened(s.bench.now());
  const std::size_t mark = s.bench.sink.writes.size();
  s.bench.run(5.0);
  EXPECT_EQ(s.state_writes_since(mark).size(), 50u);
  EXPECT_EQ(s.bench.exchange(concat({hex("2A 02 01 00 A9"), hex("2A 01 0C A7")})), hex("2A 02 0C 00 A4"));
}

// ---- Physics mapping --------------------------------------------------------------------

TEST(Scrtv4Physics, DuneAnglesRoundTripThroughTheFins) {
  Scrt s;
  auto physics = lauv_actuator_physics();
  s.bench.exchange(hex("2A 02 01 0A A3"));
  for (double deg = -25.0; deg <= 25.0; deg += 2.5) {
    for (int i = 0; i < 4; ++i) {
      const double wanted = (i % 2 == 0 ? deg : -deg) * kDeg;
      for (const auto& f : strict_frames(s.bench.exchange(servo_set(i, dune_demand(wanted, i)))))
        EXPECT_EQ(f.cmd, 0x01) << "no reply to SERVO_SET, only the stream";
      EXPECT_NEAR(s.bench.world.setpoints.fin_angles_rad[i], wanted, 0.2 * kDeg + 1e-12) << "half a 0.4 deg step";
    }
    // 50 deg at 300 deg/s takes 0.17 s: after 0.3 s the fins are there.
    s.bench.run_with_physics(0.3, physics);
    const std::size_t mark = s.bench.sink.writes.size();
    s.bench.run_with_physics(0.1, physics);
    const auto states = s.state_writes_since(mark);
    ASSERT_EQ(states.size(), 1u);
    for (int i = 0; i < 4; ++i) {
      const double wanted = (i % 2 == 0 ? deg : -deg) * kDeg;
      const double fed_back = dune_angle_rad(position_of(states[0].bytes, i), i);
      EXPECT_NEAR(fed_back, s.bench.world.actuators.fin_angles_rad[i], 0.5 * kDeg + 1e-9) << "whole degrees";
      EXPECT_NEAR(fed_back, wanted, 0.7 * kDeg + 1e-9) << "servo " << i << " at " << deg;
      const int mA = current_mA_of(states[0].bytes, i);
      EXPECT_GE(mA, 100);
      EXPECT_LE(mA, 300);
    }
  }
}

TEST(Scrtv4Physics, StatePositionsFollowTheSlewingFin) {
  Scrt s;
  auto physics = lauv_actuator_physics();
  s.bench.exchange(hex("2A 02 01 0A A3"));
  s.bench.exchange(servo_set(2, 37));  // device -25.2 deg: DUNE +25.2, held at the model's 25 deg stop
  s.bench.run_with_physics(0.5, physics);
  // Right after a STATE frame, across the whole travel (50 deg at 300 deg/s: 0.17 s).
  while (s.bench.sink.writes.empty() || s.bench.sink.writes.back().t_s < s.bench.now() - s.bench.dt())
    s.bench.run_with_physics(s.bench.dt(), physics);
  s.bench.exchange(hex("2A 03 09 02 A3 81"));  // servo 2 to DUNE -25 deg
  const std::size_t mark = s.bench.sink.writes.size();
  std::vector<double> fin_at_state;
  for (int k = 0; k < 30; ++k) {
    const std::size_t before = s.bench.sink.writes.size();
    s.bench.run_with_physics(s.bench.dt(), physics);
    if (s.bench.sink.writes.size() > before) fin_at_state.push_back(s.bench.world.actuators.fin_angles_rad[2]);
  }
  const auto states = s.state_writes_since(mark);
  ASSERT_EQ(states.size(), 3u);
  ASSERT_EQ(fin_at_state.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    // Device sense: mirrored servo, P = round(-deg(fin) + 40).
    EXPECT_EQ(position_of(states[k].bytes, 2), std::lround(-fin_at_state[k] / kDeg + 40)) << k;
  }
  EXPECT_GT(position_of(states[0].bytes, 2), 15) << "caught moving";
  EXPECT_LT(position_of(states[0].bytes, 2), 65) << "caught moving";
  EXPECT_EQ(position_of(states.back().bytes, 2), 65) << "at the model's 25 deg stop";
  EXPECT_LT(std::abs(dune_angle_rad(65, 2) - -25.2 * kDeg), 12 * kDeg) << "inside DUNE's position-fault threshold";
}

TEST(Scrtv4Physics, PerServoExcursionsAreReportedAndUsed) {
  shim::Scrtv4Params p = quiet_params();
  p.excursion_min_deg = {30, 35, 40, 45};
  p.excursion_max_deg = {50, 45, 40, 35};
  Scrt s(p);
  const auto frames = strict_frames(s.bench.exchange(hex("2A 01 04 AF")));
  ASSERT_EQ(frames.size(), 1u);
  const Bytes& eff = frames[0].payload;
  ASSERT_EQ(eff.size(), 42u);
  for (int i = 0; i < 4; ++i) {
    const auto u16_at = [&](std::size_t off) { return eff[off] | (eff[off + 1] << 8); };
    const double em = p.excursion_min_deg[i], ep = p.excursion_max_deg[i];
    EXPECT_EQ(u16_at(18 + 2 * i), em);
    EXPECT_EQ(u16_at(26 + 2 * i), ep);
    EXPECT_EQ(u16_at(34 + 2 * i), em + ep);
    EXPECT_NE(u16_at(18 + 2 * i), 0);
    EXPECT_NE(u16_at(26 + 2 * i), 0);
    // DUNE's centre and +-20 deg land within half a step of the asked angle.
    for (double deg : {-20.0, 0.0, 20.0}) {
      s.bench.exchange(servo_set(i, dune_demand(deg * kDeg, i, em, ep)));
      EXPECT_NEAR(s.bench.world.setpoints.fin_angles_rad[i], deg * kDeg, 0.5 * (em + ep) / 200 * kDeg + 1e-12);
    }
    s.bench.world.actuators.fin_angles_rad[i] = s.bench.world.setpoints.fin_angles_rad[i];
  }
  const std::size_t mark = s.bench.sink.writes.size();
  s.bench.exchange(hex("2A 02 01 0A A3"));
  const auto states = s.state_writes_since(mark);
  ASSERT_EQ(states.size(), 1u);
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(dune_angle_rad(position_of(states[0].bytes, i), i, p.excursion_min_deg[i]), 20 * kDeg, 0.5 * kDeg + 1e-9);
}

TEST(Scrtv4Physics, CurrentsArePlausibleWithNoise) {
  shim::Scrtv4Params p;  // default noise and jitter
  Scrt s(p);
  s.bench.exchange(hex("2A 02 01 0A A3"));
  for (int i = 0; i < 4; ++i) s.bench.world.actuators.fin_angles_rad[i] = (i % 2 ? 25.0 : -25.0) * kDeg;
  s.bench.run(20.0);
  const auto states = s.state_writes_since(0);
  ASSERT_GE(states.size(), 200u);
  int distinct = 0, last = -1;
  for (const auto& st : states) {
    for (int i = 0; i < 4; ++i) {
      const int mA = current_mA_of(st.bytes, i);
      EXPECT_GT(mA, 100);
      EXPECT_LT(mA, 500) << "below the monitor's first fault threshold";
      if (i == 0 && mA != last) ++distinct, last = mA;
    }
  }
  EXPECT_GT(distinct, 10) << "a live reading, not a constant";
}

// ---- Captures ----------------------------------------------------------------------------

struct Replay {
  std::vector<double> request_t;  // step time each driver line arrived at
};

// Sends a section's driver lines at their times (physics running), then runs `tail_s` more.
Replay replay(Scrt& s, const std::vector<CaptureLine>& lines, char section, double tail_s) {
  auto physics = lauv_actuator_physics();
  Replay r;
  for (const auto& l : lines) {
    if (l.section != section || !l.from_driver) continue;
    while (s.bench.now() + s.bench.dt() <= l.t_rel_s + 1e-9) s.bench.run_with_physics(s.bench.dt(), physics);
    r.request_t.push_back(s.bench.now());
    s.bench.send(l.bytes);
  }
  s.bench.run_with_physics(tail_s, physics);
  return r;
}

TEST(Scrtv4Capture, SectionB_StartupHandshake) {
  Scrt s(quiet_params(), 0.0);
  const auto lines = load_capture("scrtv4");
  const Replay r = replay(s, lines, 'B', 2.0);
  ASSERT_EQ(r.request_t.size(), 4u);
  const auto frames = s.frames_since(0);
  std::vector<CheckedFrame> replies;
  for (const auto& f : frames)
    if (f.cmd != 0x01) replies.push_back(f);
  ASSERT_EQ(replies.size(), 3u);
  EXPECT_EQ(replies[0].raw, hex("2A 02 0C 00 A4"));
  EXPECT_EQ(replies[1].raw, hex("2A 08 02 32 00 20 4E 00 00 C8 B4"));
  EXPECT_EQ(replies[2].raw.size(), 46u);
  EXPECT_EQ(replies[2].cmd, 0x04);
  // The STATE stream starts with STATE[10] (the last line), within 1 s, at 10 Hz.
  const auto states = s.state_writes_since(0);
  ASSERT_EQ(states.size(), 20u);
  EXPECT_GE(states[0].t_s, r.request_t[3]);
  EXPECT_LT(states[0].t_s - r.request_t[3], 1.0);
  for (std::size_t k = 1; k < states.size(); ++k) EXPECT_NEAR(states[k].t_s - states[k - 1].t_s, 0.1, 1e-9);
  // The driver centred for R = 255 (demand 128); with R = 200 that is +11.2 deg on each device.
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(s.twin.demand(i), 128);
    EXPECT_NEAR(s.bench.world.setpoints.fin_angles_rad[i], kDir[i] * 11.2 * kDeg, 1e-12);
    EXPECT_EQ(position_of(states.back().bytes, i), 51) << "the fins followed";
  }
}

TEST(Scrtv4Capture, SectionC_FinCommandsDuringAPlan) {
  Scrt s(quiet_params(), 0.0);
  const auto lines = load_capture("scrtv4");
  replay(s, lines, 'B', 1.0);
  const std::size_t mark = s.bench.sink.writes.size();
  const Replay r = replay(s, lines, 'C', 0.3);
  ASSERT_EQ(r.request_t.size(), 16u);
  // SERVO_SET needs no reply: only the STATE stream comes back, every 100 ms.
  const auto frames = s.frames_since(mark);
  for (const auto& f : frames) {
    EXPECT_EQ(f.cmd, 0x01);
    EXPECT_EQ(f.payload.size(), 48u);
  }
  const auto states = s.state_writes_since(mark);
  EXPECT_GE(states.size(), 580u);  // 2.9 s .. 61.3 s without a gap
  for (std::size_t k = 1; k < states.size(); ++k) EXPECT_NEAR(states[k].t_s - states[k - 1].t_s, 0.1, 1e-9);
  EXPECT_EQ(s.twin.counters().bad_requests, 0u);
  // The last demand of each servo in the capture (0x80 0x82 0x7D 0x7F).
  const int last_demand[4] = {0x80, 0x82, 0x7D, 0x7F};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(s.twin.demand(i), last_demand[i]);
    const double device_deg = -40 + last_demand[i] * 0.4;
    EXPECT_NEAR(s.bench.world.setpoints.fin_angles_rad[i], kDir[i] * device_deg * kDeg, 1e-12);
    EXPECT_EQ(position_of(states.back().bytes, i), std::lround(device_deg + 40));
  }
}

TEST(Scrtv4Capture, SectionB_ByteAtATime) {
  Scrt whole(quiet_params(), 0.0), split(quiet_params(), 0.0);
  const auto lines = load_capture("scrtv4");
  Bytes all;
  for (const auto& l : lines)
    if (l.section == 'B' && l.from_driver) all = concat({all, l.bytes});
  whole.bench.run(1.0);
  split.bench.run(1.0);
  whole.bench.send(all);
  split.bench.send_each_byte(all);
  whole.bench.run(1.0);
  split.bench.run(1.0);
  EXPECT_EQ(split.bench.sink.bytes_since(0), whole.bench.sink.bytes_since(0));
  EXPECT_EQ(strict_frames(whole.bench.sink.bytes_since(0)).size(), 3u + 10u);
}

}  // namespace
}  // namespace lauv::test::lucl_test
