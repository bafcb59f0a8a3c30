// Floods and clients that stop reading, through the user's path: `lauv-hil run` in real time
// with the serial devices on ptys (the GPS on TCP), fed 1 MB garbage bursts on every line, a
// control client that never reads its replies and a TCP serial client that never reads. The
// daemon must keep stepping (timing.json), answer valid requests afterwards, count what it
// dropped, and exit 0 on SIGTERM within seconds with every log line whole.
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_run.h"
#include "child_process.h"
#include "driver_protocols.h"
#include "pty_driver.h"
#include "run_command.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

constexpr std::size_t kBurstBytes = 1000 * 1000;

std::vector<std::uint8_t> garbage(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::vector<std::uint8_t> bytes(n);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(random());
  return bytes;
}

// Garbage shaped like NMEA for the GPS: '$' and line ends sprinkled among bytes of every value,
// so that many "sentences" reach the twin's parser and its events, non-UTF-8 bytes included
// (escaped as \xHH in events.jsonl, which must stay valid JSON lines).
std::vector<std::uint8_t> nmea_garbage(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::vector<std::uint8_t> bytes(n);
  for (auto& b : bytes) {
    const auto r = random() % 100;
    b = r < 3 ? '$' : r < 5 ? '\r' : r < 7 ? '\n' : static_cast<std::uint8_t>(random());
  }
  return bytes;
}

int free_tcp_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

// A client with a tiny receive buffer that will never read (connect retried until timeout).
int connect_non_reader(int family, const std::string& unix_path, int port, double timeout_s) {
  const double give_up_s = wall_now_s() + timeout_s;
  while (wall_now_s() < give_up_s) {
    const int fd = ::socket(family, SOCK_STREAM | SOCK_NONBLOCK, 0);
    const int small = 1024;
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    int r = -1;
    if (family == AF_UNIX) {
      sockaddr_un a{};
      a.sun_family = AF_UNIX;
      std::strncpy(a.sun_path, unix_path.c_str(), sizeof a.sun_path - 1);
      r = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    } else {
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(static_cast<std::uint16_t>(port));
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      r = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
      if (r < 0 && errno == EINPROGRESS) {
        pollfd p{fd, POLLOUT, 0};
        int err = 0;
        socklen_t len = sizeof err;
        if (::poll(&p, 1, 1000) == 1 && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0) r = 0;
      }
    }
    if (r == 0) return fd;
    ::close(fd);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

// Writes what the peer takes within timeout_s (non-blocking); returns how much.
std::size_t write_for(int fd, const std::uint8_t* data, std::size_t n, double timeout_s) {
  std::size_t done = 0;
  const double give_up_s = wall_now_s() + timeout_s;
  while (done < n && wall_now_s() < give_up_s) {
    const ssize_t w = ::send(fd, data + done, n - done, MSG_NOSIGNAL);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
    } else {
      pollfd p{fd, POLLOUT, 0};
      ::poll(&p, 1, 20);
    }
  }
  return done;
}

// Sends the request again until the stream holds a reply `found` accepts (a driver's retry
// after garbage); what is left of the bursts in the device's buffers goes first.
bool exchange_until(int fd, const std::vector<std::uint8_t>& request, double timeout_s,
                    const std::function<bool(const std::string&)>& found, std::string& stream) {
  const double give_up_s = wall_now_s() + timeout_s;
  while (wall_now_s() < give_up_s) {
    if (write_all(fd, request) < 0) return false;
    for (const auto& c : read_chunks_for(fd, 1.0)) stream += c.bytes;
    if (found(stream)) return true;
  }
  return false;
}

bool has_keller_f48_reply(const std::string& s) {
  // The echo of FA 30 04 43, then the 10-byte reply FA 30 ... with a good CRC.
  const std::string f48("\xFA\x30\x04\x43", 4);
  for (auto at = s.find(f48); at != std::string::npos; at = s.find(f48, at + 1))
    if (at + 14 <= s.size() && s.compare(at + 4, 2, "\xFA\x30", 2) == 0 && keller_crc_ok(s.substr(at + 4, 10))) return true;
  return false;
}

bool has_gx3_cc_reply(const std::string& s) {
  for (auto at = s.find('\xCC'); at != std::string::npos; at = s.find('\xCC', at + 1))
    if (at + 79 <= s.size() && gx3_checksum_ok(s.substr(at, 79))) return true;
  return false;
}

bool has_lucl_actuate_reply(const std::string& s) {
  // 2A 07 02 <6 payload bytes> <XOR | 0x80>: the ACTUATE reply.
  for (auto at = s.find("\x2A\x07\x02"); at != std::string::npos; at = s.find("\x2A\x07\x02", at + 1)) {
    if (at + 10 > s.size()) break;
    std::uint8_t x = 0;
    for (std::size_t i = at; i < at + 9; ++i) x ^= static_cast<std::uint8_t>(s[i]);
    if (static_cast<std::uint8_t>(s[at + 9]) == (x | 0x80)) return true;
  }
  return false;
}

// Every line of a log is whole: the file ends with '\n', JSON lines parse.
void expect_whole_lines(const std::filesystem::path& file) {
  const std::string text = read_file(file.string());
  if (text.empty()) return;
  EXPECT_EQ(text.back(), '\n') << file << " ends inside a line";
  if (file.extension() == ".jsonl") {
    std::istringstream lines(text);
    std::string line;
    int n = 0;
    while (std::getline(lines, line)) {
      ++n;
      EXPECT_FALSE(nlohmann::json::parse(line, nullptr, false).is_discarded()) << file << ":" << n << ": " << line.substr(0, 200);
    }
  }
}

TEST(SerialFloodEndToEnd, GarbageBurstsAndNonReadingClientsNeitherStallNorKillTheDaemon) {
  const std::string dir = ::testing::TempDir() + "/lauv-e2e-serial-flood";
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string tty = dir + "/tty", run = dir + "/run";
  const int gps_port = free_tcp_port();
  BridgeRun bridge(ExistingFolder{dir}, serial_on({"serial.tty_dir=" + tty, "serial.devices.gps.link=tcp",
                                                  "serial.devices.gps.tcp_port=" + std::to_string(gps_port)}));

  struct Line {
    const char* name;
    speed_t speed;
    int fd = -1;
    std::size_t written = 0;
  };
  std::vector<Line> lines = {{"broom", B115200}, {"scrtv4", B115200}, {"keller", B9600}, {"ahrs", B115200}};
  for (auto& l : lines) {
    l.fd = open_like_a_driver(tty + "/" + l.name, l.speed, 10.0);
    ASSERT_GE(l.fd, 0) << l.name << "\n" << read_file(dir + "/bridge.out");
  }
  // A control client that sends requests and never reads a reply (the daemon drops it once
  // 1 MiB of replies wait), and a GPS client on TCP that never reads the NMEA stream.
  const int control = connect_non_reader(AF_UNIX, run + "/control.sock", 0, 10.0);
  ASSERT_GE(control, 0);
  std::string requests;
  for (int i = 0; i < 20000; ++i) requests += "{\"cmd\": \"links\"}\n";
  write_for(control, reinterpret_cast<const std::uint8_t*>(requests.data()), requests.size(), 3.0);
  const int gps = connect_non_reader(AF_INET, "", gps_port, 10.0);
  ASSERT_GE(gps, 0);

  // Two 1 MB garbage bursts on every line (the GPS's TCP line too, NMEA-shaped there).
  std::size_t gps_written = 0;
  for (int burst = 0; burst < 2; ++burst) {
    for (auto& l : lines) {
      const auto bytes = garbage(kBurstBytes, 1000 * burst + l.fd);
      ASSERT_GT(write_all(l.fd, bytes), 0.0) << l.name << " burst " << burst << ": " << std::strerror(errno);
      l.written += bytes.size();
    }
    const auto bytes = nmea_garbage(kBurstBytes, 77 + burst);
    gps_written += write_for(gps, bytes.data(), bytes.size(), 5.0);
  }
  EXPECT_GT(gps_written, 0u);

  // Valid requests are answered afterwards (a driver retries until it is).
  std::string stream;
  EXPECT_TRUE(exchange_until(lines[2].fd, {0xFA, 0x30, 0x04, 0x43}, 30.0, has_keller_f48_reply, stream))
      << "Keller F48 unanswered: " << hex(stream.substr(stream.size() > 200 ? stream.size() - 200 : 0));
  stream.clear();
  EXPECT_TRUE(exchange_until(lines[3].fd, {0xCC}, 30.0, has_gx3_cc_reply, stream)) << "3DM-GX3 CC poll unanswered";
  stream.clear();
  EXPECT_TRUE(exchange_until(lines[0].fd, {0x2A, 0x03, 0x02, 0xC3, 0x6A, 0x82}, 30.0, has_lucl_actuate_reply, stream))
      << "BROOM ACTUATE unanswered";

  // The control socket still answers another client, and shows the drops.
  const auto status = run_command(fmt::format("{} ctl --socket {}/control.sock status", binary_path("lauv-hil"), run));
  ASSERT_EQ(status.exit_code, 0) << status.err;
  const auto st = nlohmann::json::parse(status.out);
  EXPECT_GT(st["serial_rx_lost_bytes"].get<std::uint64_t>(), 0u) << status.out;

  const auto stop_start = std::chrono::steady_clock::now();
  EXPECT_EQ(bridge.stop(), 0) << bridge.output();
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - stop_start).count();
  std::cout << "SIGTERM to exit: " << stop_s << " s\n";
  EXPECT_LT(stop_s, 5.0);
  for (auto& l : lines) ::close(l.fd);
  ::close(control);
  ::close(gps);

  const auto summary = nlohmann::json::parse(read_file(run + "/summary.json"));
  for (const auto& l : lines) {
    const auto& s = summary["serial"][l.name];
    // Every byte the driver wrote reached the link; what the device's buffer could not hold
    // is counted as overrun.
    EXPECT_GE(s["bytes_in"].get<std::uint64_t>(), l.written) << l.name;
    EXPECT_GT(s["rx_overrun_bytes"].get<std::uint64_t>(), l.written / 2) << l.name << s.dump();
    EXPECT_LE(s["rx_buffer_max_bytes"].get<std::uint64_t>(), 4096u) << l.name;
    EXPECT_LE(s["tx_queue_max_bytes"].get<std::uint64_t>(), 4096u) << l.name;
  }
  EXPECT_GT(summary["serial"]["gps"]["rx_overrun_bytes"].get<std::uint64_t>(), 0u);
  // The Keller takes the garbage no faster than its 9600-baud line carries it (the rest is
  // the overrun above), so its RS-485 echo, sent on the same line, never fills its transmit
  // queue: nothing lost on the way out.
  EXPECT_EQ(summary["serial"]["keller"]["tx_overflow_bytes"].get<std::uint64_t>(), 0u);
  EXPECT_LE(summary["serial"]["keller"]["tx_queue_max_bytes"].get<std::uint64_t>(), 256u);

  const auto timing = nlohmann::json::parse(read_file(run + "/timing.json"));
  const double lateness_max_s = timing["metrics"]["step_lateness"]["max_s"].get<double>();
  std::cout << "step lateness max under garbage bursts: " << lateness_max_s * 1e3 << " ms, p99 "
            << timing["metrics"]["step_lateness"]["p99_s"].get<double>() * 1e3 << " ms\n";
  RecordProperty("step_lateness_max_ms", std::to_string(lateness_max_s * 1e3));
  EXPECT_LT(lateness_max_s, 1.0);  // ~ms on an idle machine; generous for a loaded one
  EXPECT_GT(timing["metrics"]["step_lateness"]["count"].get<std::uint64_t>(), 100u);

  for (const auto& entry : std::filesystem::directory_iterator(run))
    if (entry.is_regular_file()) expect_whole_lines(entry.path());
}

TEST(SerialFloodEndToEnd, AScenarioThatCanNeverFitItsLineIsAConfigErrorNamingFileAndLine) {
  const std::string dir = ::testing::TempDir() + "/lauv-e2e-serial-flood-limit";
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  {
    std::ofstream f(dir + "/too-much.yaml");
    f << "faults:\n  - {name: fine, kind: garbage, target: {device: keller}, params: {rate_hz: 10}}\n"
         "  - {name: firehose, kind: garbage, target: {device: ahrs}, params: {rate_hz: 100000}}\n";
  }
  const auto r = run_command(fmt::format(
      "{} run --config {} --set devices_on=serial --set serial.tty_dir={}/tty --log-dir {}/run --control none --fast "
      "--duration 1 --quiet --scenario {}/too-much.yaml",
      binary_path("lauv-hil"), source_path("config/lauv.yaml"), dir, dir, dir));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("too-much.yaml:3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("garbage at 100000 Hz (8.5 bytes a chunk on average) needs 850000 bytes/s; the line carries 11520 bytes/s at "
                       "115200 baud"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace lauv::test
