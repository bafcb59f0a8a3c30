// What peers outside the daemon do must end only that peer, never the run: TCP clients of a
// serial line that reset at once or come second, a --pcap FIFO whose reader quits. Through the
// user's path: `lauv-hil run` as a child process, this test as the peers.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <regex>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_facts.h"
#include "bridge_run.h"
#include "child_process.h"
#include "loopback_tcp.h"
#include "run_command.h"
#include "test_files.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

std::string fresh_dir(const std::string& name) { return fresh_test_dir("lauv-peers-" + name + "-" + std::to_string(::getpid())); }

// config/lauv-serial.yaml with these --set, not --quiet (the tests read what it prints).
BridgeRunOptions serial_only(std::vector<std::string> sets) {
  BridgeRunOptions o;
  o.config = source_path("config/lauv-serial.yaml");
  o.can_interface = "";
  o.sets = std::move(sets);
  o.quiet = false;
  return o;
}

// What the peer reads until `text` shows up (true) or the server closes / the timeout (false).
bool read_until(int fd, const std::string& text, std::string& got, double timeout_s = kFactTimeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (got.find(text) == std::string::npos) {
    if (std::chrono::steady_clock::now() > end) return false;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    char buffer[512];
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) return false;
    got.append(buffer, static_cast<std::size_t>(n));
  }
  return true;
}

// True when the server closes the connection within the timeout.
bool closed_by_server(int fd, double timeout_s = kFactTimeout_s) {
  std::string ignored;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    char buffer[512];
    if (::read(fd, buffer, sizeof buffer) <= 0) return true;
  }
  return false;
}

nlohmann::json tcp_link(const std::string& run_dir) {
  const auto links = ctl_result(run_dir, "links");
  if (!links.is_object()) return nullptr;
  for (const auto& l : links["links"])
    if (l.contains("clients_accepted")) return l;
  return nullptr;
}

TEST(OutsidePeers, ResetsAndSecondClientsOnATcpSerialLineEndOnlyThatPeer) {
  const std::string dir = fresh_dir("tcp");
  BridgeRun bridge(ExistingFolder{dir}, serial_only({"serial.tty_dir=" + dir + "/tty", "serial.devices.gps.link=tcp",
                                                    "serial.devices.gps.tcp_port=0", "serial.devices.gps.epoch_period_s=0.2"}));
  // Port 0: the port the kernel chose, on stderr and in events.jsonl.
  ASSERT_TRUE(wait_for_text(dir + "/bridge.out", "on tcp 127.0.0.1:")) << read_file(dir + "/bridge.out");
  std::smatch m;
  const std::string out = read_file(dir + "/bridge.out");
  ASSERT_TRUE(std::regex_search(out, m, std::regex("on tcp 127\\.0\\.0\\.1:([0-9]+)")));
  const int port = std::stoi(m[1]);
  ASSERT_GT(port, 0);
  EXPECT_TRUE(wait_for_text(dir + "/run/events.jsonl", fmt::format(R"("event":"tcp_listening","detail":"127.0.0.1:{}")", port)));

  // Clients that connect and reset at once (SO_LINGER 0): each one ends itself only.
  constexpr int kResets = 30;
  for (int i = 0; i < kResets; ++i) {
    const int fd = connect_loopback_tcp(port);
    ASSERT_GE(fd, 0);
    const linger reset{1, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &reset, sizeof reset);
    ::close(fd);
  }
  ASSERT_TRUE(wait_until([&] {
    const auto l = tcp_link(dir + "/run");
    return l.is_object() && l["client_errors"] == kResets;  // before it was served or while it had the line
  })) << tcp_link(dir + "/run").dump() << "\n" << read_file(dir + "/bridge.out");
  ASSERT_TRUE(bridge.running()) << read_file(dir + "/bridge.out");

  // A reader gets the GPS's sentences; a second client is refused, the reader keeps the line.
  const int reader = connect_loopback_tcp(port);
  ASSERT_GE(reader, 0);
  std::string got;
  ASSERT_TRUE(read_until(reader, "\r\n$G", got)) << got;
  constexpr int kProbes = 10;
  for (int i = 0; i < kProbes; ++i) {
    const int probe = connect_loopback_tcp(port);
    ASSERT_GE(probe, 0);
    EXPECT_TRUE(closed_by_server(probe)) << "probe " << i;
    ::close(probe);
  }
  got.clear();
  EXPECT_TRUE(read_until(reader, "\r\n$G", got)) << "the reader lost the line: " << got;
  ::close(reader);

  EXPECT_EQ(bridge.stop(), 0) << read_file(dir + "/bridge.out");
  const auto summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  const auto& gps = summary["serial"]["gps"];
  EXPECT_EQ(gps["clients_refused"], kProbes) << gps.dump();
  EXPECT_EQ(gps["client_errors"], kResets) << gps.dump();
  EXPECT_GE(gps["clients_accepted"], 1) << gps.dump();
  EXPECT_TRUE(wait_for_text(dir + "/run/events.jsonl", R"("event":"tcp_client_refused")", 1.0));
}

TEST(OutsidePeers, ATcpSerialLineOnANonLoopbackAddressNeedsTcpAllowRemote) {
  const std::string dir = fresh_dir("remote");
  const std::string base = fmt::format(
      "'{}' run --config '{}' --set serial.tty_dir={}/tty --set serial.devices.gps.link=tcp --set "
      "serial.devices.gps.tcp_address=0.0.0.0 --fast --duration 0.1 --quiet --control none",
      binary_path("lauv-hil"), source_path("config/lauv-serial.yaml"), dir);
  const CommandResult refused = run_command(base + " --log-dir " + dir + "/refused");
  EXPECT_EQ(refused.exit_code, 5) << refused.err;
  EXPECT_NE(refused.err.find("tcp_allow_remote"), std::string::npos) << refused.err;
  const CommandResult allowed = run_command(base + " --set serial.devices.gps.tcp_allow_remote=true --log-dir " + dir + "/allowed");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
}

// A run that cannot keep real time says so (here: the daemon stopped for a while, as a
// loaded machine or a swapping one would): a warning on stderr, an event, the count at the end.
TEST(OutsidePeers, ARunThatFallsBehindRealTimeSaysSo) {
  const std::string dir = fresh_dir("behind");
  BridgeRun bridge(ExistingFolder{dir}, serial_only({"serial.tty_dir=" + dir + "/tty"}));
  ASSERT_TRUE(wait_for_sim_time(dir + "/run", 0.5)) << read_file(dir + "/bridge.out");
  ASSERT_EQ(::kill(bridge.pid(), SIGSTOP), 0);
  ::usleep(600000);  // the machine "does not keep up" for 0.6 s
  ASSERT_EQ(::kill(bridge.pid(), SIGCONT), 0);
  EXPECT_TRUE(wait_for_text(dir + "/run/events.jsonl", R"("event":"behind_real_time")")) << read_file(dir + "/bridge.out");
  EXPECT_EQ(bridge.stop(), 0);
  const std::string out = read_file(dir + "/bridge.out");
  EXPECT_NE(out.find("lauv-hil: warning: the loop is "), std::string::npos) << out;
  EXPECT_NE(out.find("behind real time 1 time(s)"), std::string::npos) << out;
  const auto summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  EXPECT_EQ(summary["behind_real_time_warnings"], 1);
  EXPECT_GE(summary["max_step_lateness_s"].get<double>(), 0.5);
}

// --pcap into a FIFO (on vcan0: inside User-Mode Linux where the kernel has no CAN): the run says it waits for a reader; when the reader quits, the write
// error (EPIPE) is reported like any other (stderr, event, summary, exit 1), not SIGPIPE.
TEST(OutsidePeers, APcapFifoWhoseReaderQuitsIsAWriteErrorNotADeath) {
  const std::string dir = fresh_dir("fifo");
  const std::string fifo = dir + "/capture.pcapng";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  BridgeRunOptions pcap;
  pcap.extra = {"--pcap", fifo};
  pcap.quiet = false;  // it says it waits for the reader
  BridgeRun bridge(ExistingFolder{dir}, pcap);
  ASSERT_TRUE(wait_for_text(dir + "/bridge.out", "waiting for a reader of the FIFO " + fifo)) << read_file(dir + "/bridge.out");
  const int reader = ::open(fifo.c_str(), O_RDONLY);
  ASSERT_GE(reader, 0);
  char header[4];
  ASSERT_EQ(::read(reader, header, sizeof header), 4);  // the pcapng section header block
  EXPECT_EQ(std::string(header, 4), std::string("\x0a\x0d\x0d\x0a", 4));
  ::close(reader);
  ASSERT_TRUE(wait_for_text(dir + "/bridge.out", "Broken pipe")) << read_file(dir + "/bridge.out");
  ASSERT_TRUE(bridge.running());
  EXPECT_EQ(bridge.stop(), 1) << read_file(dir + "/bridge.out");
  const auto summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  ASSERT_EQ(summary["log_write_errors"].size(), 1u) << summary.dump();
  EXPECT_NE(summary["log_write_errors"][0].get<std::string>().find(fifo), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
