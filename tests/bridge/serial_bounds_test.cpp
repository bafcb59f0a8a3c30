// The bounds of a serial port: the UART pacer's queue (ordered, capped, O(log n) a push),
// the device's receive buffer and its line-rate budget per step. Every byte is either
// carried or counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <unistd.h>

#include "logging/run_logs.h"
#include "runtime/serial_port_runtime.h"
#include "time/clock.h"
#include "timing/step_timing_recorder.h"
#include "transport/byte_pacer.h"

namespace lauv::bridge {
namespace {

constexpr std::size_t TcpPendingCap = 64 * 1024;  // TcpServerLink's kMaxPendingBytes

TEST(BytePacerOrder, ManyBlocksPushedOutOfOrderLeaveByStartTimeThenPushOrderEachWhole) {
  BytePacer pacer(1200, 10, 1 << 20);  // slow: nothing leaves while they are pushed
  struct Pushed {
    double t_s;
    int order;
    std::vector<std::uint8_t> bytes;
  };
  std::mt19937 random(7);
  std::vector<Pushed> pushed;
  for (int i = 0; i < 2000; ++i) {
    const double t_s = 1.0 + static_cast<double>(random() % 50) * 0.01;  // many equal start times
    std::vector<std::uint8_t> bytes(1 + random() % 5);
    for (auto& b : bytes) b = static_cast<std::uint8_t>(random());
    ASSERT_TRUE(pacer.push(bytes.data(), bytes.size(), t_s));
    pushed.push_back({t_s, i, bytes});
  }
  std::stable_sort(pushed.begin(), pushed.end(), [](const Pushed& a, const Pushed& b) { return a.t_s < b.t_s; });
  std::vector<std::uint8_t> expected;
  for (const auto& p : pushed) expected.insert(expected.end(), p.bytes.begin(), p.bytes.end());
  EXPECT_EQ(pacer.queued(), expected.size());
  // The first byte goes at the earliest start; then back to back (every start is long past).
  EXPECT_NEAR(pacer.next_departure_s(), pushed.front().t_s, 1e-12);
  std::vector<std::uint8_t> out;
  const double end_s = pushed.front().t_s + static_cast<double>(expected.size()) * pacer.byte_time_s();
  EXPECT_EQ(pacer.pop_due(end_s - 0.5 * pacer.byte_time_s(), out), expected.size());
  EXPECT_EQ(out, expected);
  EXPECT_TRUE(pacer.empty());
  EXPECT_EQ(pacer.counters().bytes_dropped, 0u);
}

TEST(BytePacerOrder, ABlockPushedWhileAnotherIsOnTheWireWaitsForItsEnd) {
  BytePacer pacer(9600);
  const double byte_s = 10.0 / 9600;
  const std::vector<std::uint8_t> a{1, 2, 3, 4}, b{9};
  pacer.push(a.data(), a.size(), 0.0);
  std::vector<std::uint8_t> out;
  EXPECT_EQ(pacer.pop_due(1.5 * byte_s, out), 2u);  // two bytes of a are out
  pacer.push(b.data(), b.size(), 0.0);              // due at once, but a is on the wire
  EXPECT_NEAR(pacer.next_departure_s(), 2 * byte_s, 1e-12);
  EXPECT_EQ(pacer.pop_due(10 * byte_s, out), 3u);
  EXPECT_EQ(out, (std::vector<std::uint8_t>{1, 2, 3, 4, 9}));
}

TEST(BytePacerCap, ABlockThatDoesNotFitIsDroppedWholeAndCounted) {
  BytePacer pacer(115200, 10, 100);
  std::vector<std::uint8_t> block(60, 0xAA);
  EXPECT_TRUE(pacer.push(block.data(), 60, 0.0));
  EXPECT_FALSE(pacer.push(block.data(), 50, 0.0));  // 110 > 100
  EXPECT_TRUE(pacer.push(block.data(), 40, 0.0));   // exactly full
  EXPECT_FALSE(pacer.push(block.data(), 1, 0.0));
  EXPECT_EQ(pacer.queued(), 100u);
  EXPECT_EQ(pacer.counters().blocks_dropped, 2u);
  EXPECT_EQ(pacer.counters().bytes_dropped, 51u);
  EXPECT_EQ(pacer.counters().max_queued_bytes, 100u);
  std::vector<std::uint8_t> out;
  pacer.pop_due(60 * pacer.byte_time_s() - 1e-9, out);  // the first block has left
  EXPECT_EQ(out.size(), 60u);
  EXPECT_TRUE(pacer.push(block.data(), 50, 0.0));  // room again
  EXPECT_EQ(pacer.queued(), 90u);
}

TEST(BytePacerCap, AnEchoOfTenMegabytesAtKellerSpeedQueuesOnlyTheBuffer) {
  BytePacer pacer(9600);  // the default 4 KiB: 4.3 s of line at 9600 baud, not hours
  const std::uint8_t byte = 0x5A;
  const std::size_t n = 10 * 1000 * 1000;
  for (std::size_t i = 0; i < n; ++i) pacer.push(&byte, 1, 0.0);
  EXPECT_EQ(pacer.queued(), BytePacer::kDefaultCapacityBytes);
  EXPECT_EQ(pacer.counters().bytes_dropped, n - BytePacer::kDefaultCapacityBytes);
  EXPECT_NEAR(static_cast<double>(pacer.queued()) * pacer.byte_time_s(), 4.27, 0.01);
}

// A link whose received bytes the test hands over; it records what the port writes.
class FakeLink : public SerialLink {
 public:
  std::optional<std::string> open() override { return std::nullopt; }
  void start(BytesHandler, EventHandler) override {}
  void write(const std::uint8_t* data, std::size_t n) override { written.insert(written.end(), data, data + n); }
  int line_baud() const override { return 0; }
  std::string describe() const override { return "fake"; }
  std::vector<std::uint8_t> written;
};

// Takes every byte (noting in which step) and echoes it, like a transceiver's local echo.
class EchoTwin : public shim::SerialTwin {
 public:
  EchoTwin() : shim::SerialTwin("echo", nullptr) {}
  int default_baud() const override { return 115200; }
  double next_deadline_s() const override { return pending_echo.empty() ? kNoDeadline_s : last_t_s; }
  void receive(const std::uint8_t* data, std::size_t n, double t_s, const shim::DeviceWorld&) override {
    received.insert(received.end(), data, data + n);
    per_step.push_back(n);
    last_t_s = t_s;
    if (reply_latency_s >= 0.0) {
      send(t_s + reply_latency_s, std::vector<std::uint8_t>(data, data + n));  // a device's reply, decided now
    } else {
      pending_echo.insert(pending_echo.end(), data, data + n);
    }
  }
  void reset(double) override { discard_unsent(); }
  double reply_latency_s = -1.0;  // >= 0: the bytes come back as the device's reply after this
  void advance(double t_s, double, const shim::DeviceWorld&) override {
    for (std::uint8_t b : pending_echo) send_line_echo(t_s, &b, 1);
    pending_echo.clear();
  }
  std::vector<std::uint8_t> received, pending_echo;
  std::vector<std::size_t> per_step;
  double last_t_s = 0.0;
};

struct NoEvents : shim::EventSink {
  void event(double, const std::string&, const std::string& kind, const std::string&) override { kinds.push_back(kind); }
  std::vector<std::string> kinds;
};

// The runner's side for one port: the truth the twin sees, virtual time (fast mode).
struct FakeWorld : DeviceWorldSource {
  shim::DeviceWorld world_for(std::optional<DeviceId>) override { return {state, actuators, setpoints, environment}; }
  shim::TwinOutput& setpoint_output() override { return no_setpoints; }
  void input_taken(double) override {}
  void deadlines_changed() override {}
  sim::VehicleState state;
  sim::ActuatorState actuators;
  sim::ActuatorSetpoints setpoints;
  shim::TwinOutput no_setpoints;  // the echo twin commands nothing
  sim::EnvironmentParams environment;
};

struct SerialPortBounds : ::testing::Test {
  SerialPortBounds() {
    folder = std::filesystem::temp_directory_path() / ("serial-bounds-" + std::to_string(::getpid()));
    std::filesystem::create_directories(folder);
    logs = std::make_unique<RunLogs>(folder.string());
    context = std::make_unique<RuntimeContext>(RuntimeContext{clock, *logs, events, timing, world});
    auto t = std::make_unique<EchoTwin>();
    twin = t.get();
    auto l = std::make_unique<FakeLink>();
    link = l.get();
    port = std::make_unique<SerialPortRuntime>(device_id("serial/broom") /* any serial row: it only names the port */, std::move(t), std::move(l), 115200, (folder / "serial.log").string(), *context);
  }
  ~SerialPortBounds() override {
    port.reset();
    std::filesystem::remove_all(folder);
  }
  // What the runner does around one step: the port takes what the line carried, the twin
  // answers, and what is due before the next step leaves.
  void step(double t_s) {
    clock.advance_to(t_s);
    world.state.time_s = t_s;
    port->begin_step(t_s);
    port->take_received(t_s);
    port->after_step(t_s, dt_s);
    clock.advance_to(t_s + dt_s);
    port->run_due(t_s + dt_s);
  }
  std::filesystem::path folder;
  NoEvents events;
  Clock clock{false};
  StepTimingRecorder timing{0.01};
  FakeWorld world;
  std::unique_ptr<RunLogs> logs;
  std::unique_ptr<RuntimeContext> context;
  EchoTwin* twin = nullptr;
  FakeLink* link = nullptr;
  std::unique_ptr<SerialPortRuntime> port;
  const double dt_s = 0.01;
};

TEST_F(SerialPortBounds, ABurstBeyondTheBudgetReachesTheDeviceOverSeveralStepsInOrderNothingLost) {
  std::vector<std::uint8_t> burst(3000);
  for (std::size_t i = 0; i < burst.size(); ++i) burst[i] = static_cast<std::uint8_t>(i * 7);
  step(0.0);
  port->on_received(burst.data(), burst.size());
  int steps = 0;
  for (double t = dt_s; port->receive_pending() > 0 && steps < 1000; t += dt_s, ++steps) step(t);
  EXPECT_EQ(twin->received, burst);
  // 115200 baud: 116 bytes a step on the line + the 64-byte FIFO = 180 at most per step.
  ASSERT_GE(twin->per_step.size(), 3000u / 180u);
  for (std::size_t n : twin->per_step) EXPECT_LE(n, 180u);
  const SerialPortCounters c = port->counters();
  EXPECT_EQ(c.rx_overrun_bytes, 0u);
  EXPECT_EQ(c.rx_deferred_steps, twin->per_step.size() - 1);  // every step but the last left some
  EXPECT_EQ(c.rx_buffer_max_bytes, 3000u);
}

TEST_F(SerialPortBounds, WhatOverflowsTheReceiveBufferIsCountedAndTheRestStillArrives) {
  std::vector<std::uint8_t> burst(1000 * 1000, 0x42);
  step(0.0);
  for (std::size_t at = 0; at < burst.size(); at += 4096)
    port->on_received(burst.data() + at, std::min<std::size_t>(4096, burst.size() - at));
  EXPECT_EQ(port->receive_pending(), SerialPortRuntime::kReceiveBufferBytes);
  EXPECT_EQ(port->counters().rx_overrun_bytes, burst.size() - SerialPortRuntime::kReceiveBufferBytes);
  EXPECT_EQ(std::count(events.kinds.begin(), events.kinds.end(), "rx_overrun"), 1);  // once per overrun
  int steps = 0;
  for (double t = dt_s; port->receive_pending() > 0 && steps < 1000; t += dt_s, ++steps) step(t);
  EXPECT_EQ(twin->received.size(), SerialPortRuntime::kReceiveBufferBytes);
  // The echo of all of it fits the transmit queue here (4096 bytes): none lost on the way out.
  const double t_done_s = static_cast<double>(steps) * dt_s;
  for (double t = t_done_s; t < t_done_s + 1.0; t += dt_s) step(t);
  EXPECT_EQ(link->written.size(), SerialPortRuntime::kReceiveBufferBytes);
  EXPECT_EQ(port->counters().tx_overflow_bytes, 0u);
}

// A TCP serial client that stops reading: writes never block the caller; what passes the
// link's pending cap is dropped and counted, and every byte is either sent or counted.
TEST(TcpSerialLinkBounds, AClientThatStopsReadingNeverBlocksTheWriterAndEveryByteIsCounted) {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor probe(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  const int port = probe.local_endpoint().port();
  probe.close();
  auto link = make_tcp_server_link(io, "127.0.0.1", port);
  ASSERT_FALSE(link->open());
  bool connected = false;
  link->start([](const std::uint8_t*, std::size_t) {},
              [&](SerialLinkEvent e, const std::string&) { connected = connected || e == SerialLinkEvent::kPeerOpened; });
  boost::asio::ip::tcp::socket client(io);
  client.open(boost::asio::ip::tcp::v4());
  client.set_option(boost::asio::socket_base::receive_buffer_size(1024));
  client.connect({boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  for (int i = 0; i < 1000 && !connected; ++i) io.run_one_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(connected);
  const std::vector<std::uint8_t> chunk(64 * 1024, 0x55);
  const std::size_t total = 200 * chunk.size();  // 13 MB: far beyond every socket buffer
  for (int i = 0; i < 200; ++i) {
    link->write(chunk.data(), chunk.size());  // returns at once, whatever the client does
    io.poll();
  }
  const auto& c = link->counters();
  EXPECT_GT(c.bytes_dropped, 0u);
  EXPECT_LT(c.bytes_out, total);
  EXPECT_LE(c.bytes_out + c.bytes_dropped, total);
  EXPECT_GE(c.bytes_out + c.bytes_dropped + TcpPendingCap, total);  // at most the cap still waits
  // The client goes: what still waited is counted as dropped.
  client.close();
  for (int i = 0; i < 100 && c.bytes_out + c.bytes_dropped < total; ++i) io.run_one_for(std::chrono::milliseconds(10));
  EXPECT_EQ(c.bytes_out + c.bytes_dropped, total);
}


// What a twin decides waits in the port's outbox until its time: the line sees it then, not
// when it was decided, and a power cycle before then loses it (counted as never sent).
TEST_F(SerialPortBounds, ADecidedReplyReachesTheLineAtItsTimeNotAtTheDecision) {
  twin->reply_latency_s = 0.025;
  const std::vector<std::uint8_t> request = {0x2A, 0x01, 0x00, 0xAB};
  step(0.0);
  port->on_received(request.data(), request.size());
  step(0.0);  // taken at t = 0: the reply is due at 0.025
  EXPECT_EQ(port->next_deadline_s(), 0.025);
  step(0.01);
  EXPECT_TRUE(link->written.empty());
  step(0.02);  // the step whose faults judge [0.02, 0.03)
  EXPECT_EQ(link->written, request);
  EXPECT_EQ(twin->counters().bytes_out, request.size());
}

TEST_F(SerialPortBounds, APowerCycleLosesTheRepliesTheDeviceHasNotSentYet) {
  twin->reply_latency_s = 0.025;
  const std::vector<std::uint8_t> request = {0x2A, 0x01, 0x00, 0xAB};
  step(0.0);
  port->on_received(request.data(), request.size());
  step(0.0);
  ASSERT_TRUE(port->reset_device(device_id("serial/broom"), 0.01));
  for (double t = 0.01; t < 0.2; t += dt_s) step(t);
  EXPECT_TRUE(link->written.empty());
  EXPECT_EQ(twin->counters().bytes_out, 0u);
  EXPECT_EQ(port->next_deadline_s(), shim::DeviceTwin::kNoDeadline_s);
}

}  // namespace
}  // namespace lauv::bridge
