// The serial links as the on-board driver sees them: a pty at a symlink that survives the
// driver closing, reopening and reconfiguring it; a TCP server; the UART byte pacing.
#include "transport/serial_link.h"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>

#include "transport/byte_pacer.h"

namespace lauv::bridge {
namespace {

TEST(BytePacer, BytesLeaveAtTheBaudRate) {
  BytePacer pacer(115200);
  std::vector<std::uint8_t> reply(79, 0x55);
  pacer.push(reply.data(), reply.size(), 1.0);
  // A 79-byte 3DM-GX3 reply takes 79 * 10 / 115200 = 6.86 ms on the wire.
  EXPECT_NEAR(pacer.byte_time_s() * 79, 0.006858, 1e-6);
  std::vector<std::uint8_t> out;
  EXPECT_EQ(pacer.pop_due(0.999, out), 0u);
  EXPECT_EQ(pacer.pop_due(1.0, out), 1u);                    // the first byte starts at once
  EXPECT_EQ(pacer.pop_due(1.0 + 0.003, out), 34u);           // 35 bytes started within 3 ms
  EXPECT_EQ(pacer.pop_due(1.0 + 0.0069, out), 79u - 35u);    // the rest by 6.9 ms
  // A second message queued behind the first waits for the line.
  pacer.push(reply.data(), 2, 1.0);
  EXPECT_NEAR(pacer.next_departure_s(), 1.0 + 79 * 10.0 / 115200, 1e-12);
}

TEST(BytePacer, ABlockDueEarlierGoesBeforeOneStillWaitingButNeverInsideOne) {
  BytePacer pacer(9600);  // 1.0417 ms per byte
  const double byte_s = 10.0 / 9600;
  const std::vector<std::uint8_t> late_reply{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const std::vector<std::uint8_t> echo{0xE1, 0xE2};
  pacer.push(late_reply.data(), late_reply.size(), 0.200);  // a reply a fault delayed
  pacer.push(echo.data(), echo.size(), 0.150);              // the next poll's echo, earlier
  std::vector<std::uint8_t> out;
  EXPECT_NEAR(pacer.next_departure_s(), 0.150, 1e-12);
  pacer.pop_due(0.150 + 1.5 * byte_s, out);
  EXPECT_EQ(out, echo);
  out.clear();
  pacer.pop_due(0.200, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], 1);
  // The reply is on the wire now: an earlier block waits for its end.
  pacer.push(echo.data(), echo.size(), 0.190);
  pacer.pop_due(0.200 + 9.5 * byte_s, out);
  EXPECT_EQ(out, late_reply);
  EXPECT_NEAR(pacer.next_departure_s(), 0.200 + 10 * byte_s, 1e-12);
}

struct Events {
  std::vector<std::pair<SerialLinkEvent, std::string>> list;
  bool has(SerialLinkEvent e) const {
    for (const auto& [k, d] : list)
      if (k == e) return true;
    return false;
  }
};

void run_for(boost::asio::io_context& io, double seconds) {
  io.restart();
  io.run_for(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(seconds)));
}

TEST(PtyLink, DriverOpensWritesReadsClosesReopensAndChangesBaud) {
  boost::asio::io_context io;
  const std::string path = ::testing::TempDir() + "/lauv-pty-test/tty/keller";
  auto link = make_pty_link(io, path, 9600);
  ASSERT_FALSE(link->open()) << "pty";
  std::vector<std::uint8_t> received;
  Events events;
  link->start([&](const std::uint8_t* d, std::size_t n) { received.insert(received.end(), d, d + n); },
              [&](SerialLinkEvent e, const std::string& detail) { events.list.emplace_back(e, detail); });
  ASSERT_TRUE(std::filesystem::is_symlink(path));

  for (int round = 0; round < 2; ++round) {  // open, talk, close; then again
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY);
    ASSERT_GE(fd, 0);
    termios t{};
    ASSERT_EQ(tcgetattr(fd, &t), 0);
    cfmakeraw(&t);
    cfsetspeed(&t, round == 0 ? B9600 : B57600);
    ASSERT_EQ(tcsetattr(fd, TCSANOW, &t), 0);
    const std::uint8_t request[] = {0xFA, 0x30, 0x04, 0x43};
    ASSERT_EQ(::write(fd, request, sizeof request), 4);
    run_for(io, 0.05);
    link->poll();
    const std::uint8_t reply[] = {0xFA, 0x30, 0x05, 0x14, 0x0A};
    link->write(reply, sizeof reply);
    std::uint8_t buf[16];
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_EQ(::read(fd, buf, sizeof buf), 5);
    EXPECT_EQ(buf[0], 0xFA);
    EXPECT_EQ(buf[4], 0x0A);
    ::close(fd);
    run_for(io, 0.05);
  }
  EXPECT_EQ(received.size(), 8u);
  EXPECT_EQ(link->line_baud(), 57600);
  EXPECT_TRUE(events.has(SerialLinkEvent::kBaudChanged));
  EXPECT_TRUE(events.has(SerialLinkEvent::kPeerOpened));
  EXPECT_TRUE(events.has(SerialLinkEvent::kPeerClosed));
  EXPECT_EQ(link->counters().bytes_in, 8u);
  EXPECT_EQ(link->counters().bytes_out, 10u);
}

// A world of serial vehicles has hundreds of ptys: more than the per-user inotify instances
// (fs.inotify.max_user_instances, 128 by default). Every one still reports its driver's open.
TEST(PtyLink, EveryOneOfManyPtysSeesItsDriversOpen) {
  boost::asio::io_context io;
  constexpr int kLinks = 150;
  const std::string dir = ::testing::TempDir() + "/lauv-many-ptys";
  std::filesystem::remove_all(dir);
  std::vector<std::unique_ptr<SerialLink>> links;
  std::vector<int> opened(kLinks, 0);
  for (int i = 0; i < kLinks; ++i) {
    links.push_back(make_pty_link(io, dir + "/tty" + std::to_string(i), 115200));
    ASSERT_FALSE(links.back()->open()) << i;
    links.back()->start([](const std::uint8_t*, std::size_t) {},
                        [&opened, i](SerialLinkEvent e, const std::string&) { opened[static_cast<std::size_t>(i)] += e == SerialLinkEvent::kPeerOpened; });
  }
  for (int i = 0; i < kLinks; ++i) {
    const int fd = ::open((dir + "/tty" + std::to_string(i)).c_str(), O_RDWR | O_NOCTTY);
    ASSERT_GE(fd, 0) << i;
    ::close(fd);
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::count(opened.begin(), opened.end(), 0) > 0 && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(6));  // past each link's poll period
    for (auto& link : links) link->poll();
  }
  EXPECT_EQ(std::count(opened.begin(), opened.end(), 0), 0) << "ptys that never saw the open";
}

TEST(TcpServerLink, OneClientAtATime) {
  boost::asio::io_context io;
  auto link = make_tcp_server_link(io, "127.0.0.1", 0 + 39571);
  ASSERT_FALSE(link->open());
  std::vector<std::uint8_t> received;
  Events events;
  link->start([&](const std::uint8_t* d, std::size_t n) { received.insert(received.end(), d, d + n); },
              [&](SerialLinkEvent e, const std::string& detail) { events.list.emplace_back(e, detail); });
  link->write(reinterpret_cast<const std::uint8_t*>("lost"), 4);  // nobody connected yet
  EXPECT_EQ(link->counters().bytes_dropped, 4u);
  boost::asio::ip::tcp::socket client(io);
  client.connect({boost::asio::ip::make_address("127.0.0.1"), 39571});
  boost::asio::write(client, boost::asio::buffer(std::string("$CCCFG,SRC,1*XX\r\n")));
  run_for(io, 0.05);
  EXPECT_EQ(received.size(), 17u);
  EXPECT_TRUE(events.has(SerialLinkEvent::kPeerOpened));
  link->write(reinterpret_cast<const std::uint8_t*>("ok\r\n"), 4);
  char buf[8];
  EXPECT_EQ(client.read_some(boost::asio::buffer(buf)), 4u);
  client.close();
  run_for(io, 0.05);
  EXPECT_TRUE(events.has(SerialLinkEvent::kPeerClosed));
}

}  // namespace
}  // namespace lauv::bridge

namespace lauv::bridge {
namespace {

// A "USB-serial adapter" played by a pty whose slave is reached through a symlink: pulling
// it (closing the master) and plugging another one in behind the same path.
struct FakeAdapter {
  int master = -1;
  explicit FakeAdapter(const std::string& link_path) {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    grantpt(master);
    unlockpt(master);
    std::filesystem::remove(link_path);
    std::filesystem::create_symlink(ptsname(master), link_path);
  }
  ~FakeAdapter() { unplug(); }
  void unplug() {
    if (master >= 0) ::close(master);
    master = -1;
  }
};

TEST(SerialPortLink, BusyOrMissingPortIsAClearErrorAndAnUnpluggedAdapterIsReopened) {
  boost::asio::io_context io;
  const std::string path = ::testing::TempDir() + "/lauv-fake-ttyUSB0";
  std::filesystem::remove(path);
  auto missing = make_serial_port_link(io, path, 115200);
  const auto error = missing->open();
  ASSERT_TRUE(error);
  EXPECT_NE(error->find(path), std::string::npos) << *error;

  auto adapter = std::make_unique<FakeAdapter>(path);
  auto link = make_serial_port_link(io, path, 115200);
  ASSERT_FALSE(link->open());
  auto busy = make_serial_port_link(io, path, 115200);
  const auto busy_error = busy->open();
  ASSERT_TRUE(busy_error);
  EXPECT_NE(busy_error->find("busy"), std::string::npos) << *busy_error;

  std::vector<std::uint8_t> received;
  Events events;
  link->start([&](const std::uint8_t* d, std::size_t n) { received.insert(received.end(), d, d + n); },
              [&](SerialLinkEvent e, const std::string& detail) { events.list.emplace_back(e, detail); });
  ASSERT_EQ(::write(adapter->master, "ab", 2), 2);
  run_for(io, 0.1);
  EXPECT_EQ(received.size(), 2u);

  adapter->unplug();  // the slave side now reads EOF/EIO
  run_for(io, 0.2);
  EXPECT_TRUE(events.has(SerialLinkEvent::kPeerClosed));
  adapter = std::make_unique<FakeAdapter>(path);  // plugged back in
  run_for(io, 1.5);
  EXPECT_TRUE(events.has(SerialLinkEvent::kPeerOpened));
  ASSERT_EQ(::write(adapter->master, "cd", 2), 2);
  run_for(io, 0.1);
  EXPECT_EQ(received.size(), 4u);
}

}  // namespace
}  // namespace lauv::bridge
