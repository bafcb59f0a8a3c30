// A serial line served over TCP as real serial-over-TCP servers serve it: whatever a peer
// does (reset before it is served, a second client, a flood of probes, no descriptors left)
// ends that peer only, counted and told; the line listens on loopback unless allowed.
#include "transport/serial_link.h"

#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "loopback_tcp.h"

#include <cerrno>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace lauv::bridge {
namespace {

using boost::asio::ip::tcp;

struct Recorded {
  std::vector<std::pair<SerialLinkEvent, std::string>> events;
  std::string bytes;
  int count(SerialLinkEvent e) const {
    int n = 0;
    for (const auto& [k, d] : events) n += k == e ? 1 : 0;
    return n;
  }
  std::string last(SerialLinkEvent e) const {
    std::string detail;
    for (const auto& [k, d] : events)
      if (k == e) detail = d;
    return detail;
  }
};

// Runs the io_context until pred holds (true) or a generous timeout (false).
bool run_until(boost::asio::io_context& io, const std::function<bool()>& pred, double timeout_s = 10.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    io.restart();
    io.run_for(std::chrono::milliseconds(5));
  }
  return true;
}

struct StartedLink {
  std::unique_ptr<SerialLink> link;
  Recorded seen;
  int port = 0;
};

std::unique_ptr<StartedLink> start_link(boost::asio::io_context& io, TcpServerOptions options) {
  auto s = std::make_unique<StartedLink>();
  s->link = make_tcp_server_link(io, std::move(options));
  const auto error = s->link->open();
  EXPECT_FALSE(error) << *error;
  Recorded* seen = &s->seen;
  s->link->start([seen](const std::uint8_t* d, std::size_t n) { seen->bytes.append(reinterpret_cast<const char*>(d), n); },
                 [seen](SerialLinkEvent e, const std::string& detail) { seen->events.emplace_back(e, detail); });
  const std::string listening = s->seen.last(SerialLinkEvent::kListening);
  s->port = std::stoi(listening.substr(listening.rfind(':') + 1));
  return s;
}

// A client that connects and resets at once (SO_LINGER 0): the server gets an RST, not a FIN.
void connect_and_reset(int port) {
  const int fd = test::connect_loopback_tcp(port);
  ASSERT_GE(fd, 0);
  const linger reset{1, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &reset, sizeof reset);
  ::close(fd);
}

// Reads what the server sends until it closes (EOF: true) or the timeout (false).
// The server has closed its side by the time this is called (the test waited for the link's
// counter): the client's read sees EOF (or a reset) within the timeout, waited for with poll().
bool closed_by_server(tcp::socket& client, double timeout_s = 10.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  char buffer[256];
  for (auto now = std::chrono::steady_clock::now(); now < end; now = std::chrono::steady_clock::now()) {
    pollfd p{client.native_handle(), POLLIN, 0};
    const auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(end - now).count();
    if (::poll(&p, 1, static_cast<int>(left_ms) + 1) <= 0) continue;
    const ssize_t n = ::read(client.native_handle(), buffer, sizeof buffer);
    if (n <= 0) return true;  // EOF, or ECONNRESET
  }
  return false;
}

TEST(TcpSerialLink, PortZeroListensOnTheKernelsChoiceAndSaysWhich) {
  boost::asio::io_context io;
  auto s = start_link(io, {});
  EXPECT_GT(s->port, 0);
  EXPECT_EQ(s->link->describe(), "tcp 127.0.0.1:" + std::to_string(s->port));
  tcp::socket client(io);
  client.connect({boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s->port)});
  EXPECT_TRUE(run_until(io, [&] { return s->seen.count(SerialLinkEvent::kPeerOpened) == 1; }));
}

TEST(TcpSerialLink, AClientResetBeforeItIsServedIsCountedAndTheLineGoesOn) {
  boost::asio::io_context io;
  auto s = start_link(io, {});
  // Reset while in the listen queue: accept() then returns a socket whose peer is gone.
  for (int i = 0; i < 5; ++i) {
    connect_and_reset(s->port);
    ASSERT_TRUE(run_until(io, [&] { return s->link->counters().client_errors > static_cast<unsigned>(i); }));
  }
  tcp::socket client(io);
  client.connect({boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s->port)});
  boost::asio::write(client, boost::asio::buffer(std::string("$CCCFG,SRC,1\r\n")));
  ASSERT_TRUE(run_until(io, [&] { return s->seen.bytes.size() == 14; }));
  const auto& c = s->link->counters();
  EXPECT_EQ(c.client_errors, 5u);  // each reset client ends with one error, before or after it was served
  EXPECT_GE(c.clients_accepted, 1u);
  EXPECT_EQ(s->seen.count(SerialLinkEvent::kPeerOpened) - s->seen.count(SerialLinkEvent::kPeerClosed), 1);
  s->link->write(reinterpret_cast<const std::uint8_t*>("ok\r\n"), 4);
  char buffer[4];
  EXPECT_EQ(boost::asio::read(client, boost::asio::buffer(buffer)), 4u);
}

TEST(TcpSerialLink, ASecondClientIsRefusedWhileTheFirstKeepsTheLine) {
  boost::asio::io_context io;
  auto s = start_link(io, {});
  tcp::socket first(io);
  first.connect({boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s->port)});
  ASSERT_TRUE(run_until(io, [&] { return s->link->counters().clients_accepted == 1; }));
  for (int i = 1; i <= 20; ++i) {  // connect/close probes: each one refused, none takes the line
    tcp::socket probe(io);
    probe.connect({boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s->port)});
    ASSERT_TRUE(run_until(io, [&] { return s->link->counters().clients_refused == static_cast<unsigned>(i); }));
    EXPECT_TRUE(closed_by_server(probe));
  }
  EXPECT_EQ(s->seen.count(SerialLinkEvent::kPeerRefused), 20);
  EXPECT_NE(s->seen.last(SerialLinkEvent::kPeerRefused).find("one client at a time"), std::string::npos);
  EXPECT_EQ(s->seen.count(SerialLinkEvent::kPeerClosed), 0);
  s->link->write(reinterpret_cast<const std::uint8_t*>("still mine"), 10);
  char buffer[10];
  EXPECT_EQ(boost::asio::read(first, boost::asio::buffer(buffer)), 10u);
  EXPECT_EQ(s->link->counters().bytes_dropped, 0u);
}

TEST(TcpSerialLink, WithReplaceTheNewestClientTakesTheLine) {
  boost::asio::io_context io;
  TcpServerOptions options;
  options.clients = TcpClientPolicy::kReplace;
  auto s = start_link(io, options);
  tcp::socket first(io);
  first.connect({boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s->port)});
  ASSERT_TRUE(run_until(io, [&] { return s->link->counters().clients_accepted == 1; }));
  tcp::socket second(io);
  second.connect({boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s->port)});
  ASSERT_TRUE(run_until(io, [&] { return s->link->counters().clients_accepted == 2; }));
  EXPECT_TRUE(closed_by_server(first));
  EXPECT_NE(s->seen.last(SerialLinkEvent::kPeerClosed).find("replaced by"), std::string::npos);
  EXPECT_EQ(s->link->counters().clients_refused, 0u);
}

TEST(TcpSerialLink, ANonLoopbackAddressIsRefusedUnlessAllowed) {
  boost::asio::io_context io;
  TcpServerOptions options;
  options.bind_address = "0.0.0.0";
  auto refused = make_tcp_server_link(io, options);
  const auto error = refused->open();
  ASSERT_TRUE(error);
  EXPECT_NE(error->find("tcp_allow_remote"), std::string::npos) << *error;
  options.allow_remote = true;
  auto allowed = make_tcp_server_link(io, options);
  EXPECT_FALSE(allowed->open());
}

// Out of descriptors, a pending connection cannot be taken: the acceptor waits before it
// tries again instead of spinning (about 10 tries a second, each counted).
TEST(TcpSerialLink, OutOfDescriptorsTheAcceptorBacksOffAndRecovers) {
  boost::asio::io_context io;
  auto s = start_link(io, {});
  tcp::socket client(io);
  client.open(tcp::v4());
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &saved), 0);
  rlimit tight = saved;
  tight.rlim_cur = 256;  // well above what the test uses, far below the usual limit
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &tight), 0);
  std::vector<int> spent;
  for (int fd; (fd = ::dup(0)) >= 0;) spent.push_back(fd);  // every descriptor left
  ASSERT_EQ(errno, EMFILE);
  client.connect({boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s->port)});
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(run_until(io, [&] { return s->link->counters().accept_errors >= 3; }));
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto errors = s->link->counters().accept_errors;
  for (int fd : spent) ::close(fd);
  ::setrlimit(RLIMIT_NOFILE, &saved);
  ASSERT_TRUE(run_until(io, [&] { return s->link->counters().clients_accepted == 1; }));
  // A spinning acceptor fails thousands of times in the time three backed-off tries take.
  EXPECT_LE(static_cast<double>(errors), 3.0 + waited_s / 0.1 * 2.0) << "in " << waited_s << " s";
  EXPECT_NE(s->seen.last(SerialLinkEvent::kError).find("accept"), std::string::npos);
}

}  // namespace
}  // namespace lauv::bridge
