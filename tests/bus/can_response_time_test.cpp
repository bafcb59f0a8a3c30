// The schedulability analysis (Davis, Burns, Bril, Lukkien 2007) against a hand-worked set,
// and the bus model against the analysis on the LAUV's own periodic messages: no measured
// response ever beyond its bound, and at each message's critical instant within 10 % of it.
#include "analysis/can_response_time.h"

#include <gtest/gtest.h>

#include <map>
#include <random>

#include "bus/can_bus_model.h"
#include "dbc.h"
#include "test_paths.h"

namespace lauv::bridge {
namespace {

using analysis::analyse_can_bus;
using analysis::CanPeriodicMessage;

TEST(CanResponseTime, TheRevisedAnalysisFindsTheSecondInstanceWorse) {
  // Davis et al.'s example: three 8-byte frames of 1 ms each (135 bits at 135 kbit/s), periods
  // 2.5, 3.5 and 3.5 ms, no jitter. By hand, eqs. 12-16: A: B = 1, w = 1, R = 2. B: B = 1,
  // busy period 5 (two instances), R(0) = 3, R(1) = 1.5. C: B = 0, busy period 7 (two
  // instances); R(0) = 3, but the second instance waits w = 6 (with the tau_bit in the ceiling
  // A's third instance at 5 ms counts): R(1) = 6 - 3.5 + 1 = 3.5, the first-instance-only
  // analysis' 3 is optimistic.
  const auto a = analyse_can_bus({{"C", 0x300, false, 8, 0.0035, 0.0},
                                  {"A", 0x100, false, 8, 0.0025, 0.0},
                                  {"B", 0x200, false, 8, 0.0035, 0.0}},
                                 135000.0);
  ASSERT_EQ(a.messages.size(), 3u);
  EXPECT_EQ(a.messages[0].name, "A");
  EXPECT_NEAR(a.messages[0].frame_time_s, 0.001, 1e-12);
  EXPECT_NEAR(a.messages[0].blocking_s, 0.001, 1e-12);
  EXPECT_NEAR(a.messages[0].response_s, 0.002, 1e-9);
  EXPECT_EQ(a.messages[0].instances, 1);
  EXPECT_NEAR(a.messages[1].response_s, 0.003, 1e-9);
  EXPECT_NEAR(a.messages[1].busy_period_s, 0.005, 1e-9);
  EXPECT_EQ(a.messages[1].instances, 2);
  EXPECT_NEAR(a.messages[2].blocking_s, 0.0, 1e-12);
  EXPECT_NEAR(a.messages[2].busy_period_s, 0.007, 1e-9);
  EXPECT_EQ(a.messages[2].instances, 2);
  EXPECT_NEAR(a.messages[2].response_s, 0.0035, 1e-9);
  EXPECT_TRUE(a.messages[2].schedulable);
  EXPECT_NEAR(a.utilisation, 1 / 2.5 + 2 / 3.5, 1e-9);
  // One more such frame and C misses its deadline.
  const auto over = analyse_can_bus({{"A", 0x100, false, 8, 0.0025, 0.0}, {"B", 0x200, false, 8, 0.0035, 0.0},
                                     {"C", 0x300, false, 8, 0.0035, 0.0}, {"D", 0x050, false, 8, 0.01, 0.0}},
                                    135000.0);
  EXPECT_FALSE(over.messages.back().schedulable);
  EXPECT_THROW(analyse_can_bus({{"X", 1, false, 8, 0.0, 0.0}}, 500000.0), std::invalid_argument);
  EXPECT_THROW(analyse_can_bus({{"X", 1, false, 8, 0.01, 0.0}, {"Y", 1, false, 8, 0.02, 0.0}}, 500000.0), std::invalid_argument);
}

struct LauvPeriodic {
  std::vector<CanPeriodicMessage> messages;
  std::map<std::uint32_t, std::string> node_of;  // transmitter, from the DBC
};

LauvPeriodic lauv_periodic(double jitter_s) {
  const can::Database dbc = can::Database::load_file(test::source_path("can-defs/lauv.dbc"));
  LauvPeriodic p;
  for (const auto& m : dbc.messages()) {
    if (!m.cycle_time_ms || *m.cycle_time_ms == 0) continue;
    p.messages.push_back({m.name, m.id, m.extended, static_cast<int>(m.length), *m.cycle_time_ms / 1000.0, jitter_s});
    p.node_of[m.id] = m.transmitter;
  }
  return p;
}

// An all-zero payload: a stuff bit every fifth data bit, near the worst case.
can::CanFrame heavy_frame(std::uint32_t id) {
  can::CanFrame f;
  f.id = id;
  f.len = 8;
  return f;
}

// The model with one node per transmitter (the OBC's commands from a node of their own).
struct Bus {
  CanBusModel model{500000.0};
  std::map<std::string, int> nodes;
  int node(const std::string& name) {
    auto it = nodes.find(name);
    return it != nodes.end() ? it->second : nodes[name] = model.add_node(name);
  }
};

// Release to the end of the frame's intermission, as the analysis counts C.
double response_s(const CanTransmission& t) { return t.t_start_s + t.bits / 500000.0 - t.t_release_s; }

TEST(CanResponseTime, TheModelNeverExceedsTheBoundOfTheLauvBus) {
  const double jitter_s = 0.0004;  // the twins' timers: +-0.2 ms
  const LauvPeriodic set = lauv_periodic(jitter_s);
  ASSERT_GE(set.messages.size(), 10u);
  const auto bounds = analyse_can_bus(set.messages, 500000.0);
  Bus bus;
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Every message from a random phase, each release late by up to its jitter, for 20 s.
  struct Release {
    double t_s;
    std::uint32_t id;
  };
  std::vector<Release> releases;
  for (const auto& m : set.messages) {
    const double phase_s = unit(random) * m.period_s;
    for (double t = phase_s; t < 20.0; t += m.period_s) releases.push_back({t + unit(random) * jitter_s, m.id});
  }
  std::sort(releases.begin(), releases.end(), [](const Release& a, const Release& b) { return a.t_s < b.t_s; });
  for (const auto& r : releases) bus.model.release(bus.node(set.node_of.at(r.id)), heavy_frame(r.id), r.t_s);
  std::vector<CanTransmission> out;
  bus.model.advance(1e9, 1e9, out);
  ASSERT_EQ(out.size(), releases.size());
  std::map<std::uint32_t, double> worst_s;
  for (const auto& t : out) worst_s[t.frame.id] = std::max(worst_s[t.frame.id], response_s(t));
  for (const auto& b : bounds.messages) {
    EXPECT_TRUE(b.schedulable) << b.name;
    EXPECT_LE(worst_s.at(b.id), b.response_s) << b.name;
    std::printf("%-20s 0x%03X  bound %.3f ms  measured worst %.3f ms\n", b.name.c_str(), b.id, b.response_s * 1e3, worst_s.at(b.id) * 1e3);
  }
  std::printf("utilisation %.1f %%\n", bounds.utilisation * 100.0);
}

TEST(CanResponseTime, AtItsCriticalInstantEachMessageComesWithinTenPercentOfItsBound) {
  const LauvPeriodic set = lauv_periodic(0.0);
  const auto bounds = analyse_can_bus(set.messages, 500000.0);
  for (std::size_t i = 0; i < bounds.messages.size(); ++i) {
    const auto& m = bounds.messages[i];
    // The longest lower-priority frame starts just before; then m and every higher-priority
    // message are released together, and go on at their periods.
    Bus bus;
    if (i + 1 < bounds.messages.size()) {
      const auto& blocker = bounds.messages.back();
      bus.model.release(bus.node(set.node_of.at(blocker.id)), heavy_frame(blocker.id), 0.0);
    }
    const double t0_s = 1e-6;
    for (std::size_t k = 0; k <= i; ++k) {
      const auto& hp = bounds.messages[k];
      const double period_s = std::find_if(set.messages.begin(), set.messages.end(), [&](const auto& x) { return x.id == hp.id; })->period_s;
      for (double t = t0_s; t < t0_s + 2.0 * m.busy_period_s + 0.001; t += period_s)
        bus.model.release(bus.node(set.node_of.at(hp.id)), heavy_frame(hp.id), t);
    }
    std::vector<CanTransmission> out;
    bus.model.advance(1e9, 1e9, out);
    double worst_s = 0.0;
    for (const auto& t : out)
      if (t.frame.id == m.id) worst_s = std::max(worst_s, response_s(t));
    EXPECT_LE(worst_s, m.response_s) << m.name;
    EXPECT_GE(worst_s, 0.9 * m.response_s) << m.name;
  }
}

}  // namespace
}  // namespace lauv::bridge
