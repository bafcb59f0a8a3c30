// Bytes from outside and a full disk, seen as a user sees them: `lauv-hil run` as a child
// process, a driver on a real pty, scenario files, a log folder on /dev/full or a tiny tmpfs.
// The logs must stay valid (JSON lines, escaped bytes) and a lost write must fail the run.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_run.h"
#include "bridge_facts.h"
#include "child_process.h"
#include "loopback_tcp.h"
#include "pty_driver.h"
#include "run_command.h"
#include "run_logs.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::test {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) { return lauv::test::fresh_test_dir("lauv-inputs-" + name + "-" + std::to_string(::getpid())); }

std::string lauv_hil() { return binary_path("lauv-hil"); }

// config/lauv-serial.yaml (the serial twins only) with these --set.
BridgeRunOptions serial_config(std::vector<std::string> sets) {
  BridgeRunOptions o;
  o.config = source_path("config/lauv-serial.yaml");
  o.can_interface = "";
  o.sets = std::move(sets);
  return o;
}

// One byte that is not UTF-8 on the micro-modem and on the GPS line: the daemon goes on, its
// logs quote the byte as \xFF, and summary.json and events.jsonl are whole JSON at the end.
TEST(InputsEndToEnd, NonUtf8BytesFromTheDriversAreEscapedInEveryLog) {
  const std::string dir = fresh_dir("utf8");
  const std::string tty = dir + "/tty";
  BridgeRun bridge(ExistingFolder{dir}, serial_config({"serial.tty_dir=" + tty}));
  const int umodem = open_like_a_driver(tty + "/umodem", B19200, 10.0);
  ASSERT_GE(umodem, 0) << read_file(dir + "/bridge.out");
  const int gps = open_like_a_driver(tty + "/gps", B57600, 10.0);
  ASSERT_GE(gps, 0) << read_file(dir + "/bridge.out");
  // Both booted (the modem's heartbeat, the GPS's first sentences) before the bytes go in.
  ASSERT_TRUE(wait_for_text(dir + "/run/serial-umodem.decoded.log", "dev>D $CAREV", 15.0)) << read_file(dir + "/bridge.out");
  ASSERT_TRUE(wait_for_text(dir + "/run/serial-gps.decoded.log", "dev>D", 15.0)) << read_file(dir + "/bridge.out");
  ASSERT_GT(write_all(umodem, std::string("$CC\xff\r\n")), 0.0);
  ASSERT_GT(write_all(gps, std::string("$PUBX,41,1,0007,0003,\xfe\xff,0*00\r\n")), 0.0);
  EXPECT_TRUE(wait_for_text(dir + "/run/events.jsonl", R"("device":"micromodem","event":"malformed_line","detail":"$CC\\xFF")", 15.0))
      << read_file(dir + "/run/events.jsonl");
  EXPECT_TRUE(wait_for_text(dir + "/run/serial-gps.decoded.log", "\\xFE\\xFF", 15.0)) << read_file(dir + "/run/serial-gps.decoded.log");
  EXPECT_TRUE(bridge.running()) << read_file(dir + "/bridge.out");
  ::close(umodem);
  ::close(gps);
  EXPECT_EQ(bridge.stop(), 0) << bridge.output();

  const nlohmann::json summary = read_json(dir + "/run/summary.json");
  ASSERT_TRUE(summary.is_object()) << read_file(dir + "/run/summary.json");
  EXPECT_EQ(summary["serial"]["micromodem"]["bad_requests"], 1) << summary.dump(2);
  EXPECT_EQ(summary["log_write_errors"], nlohmann::json::array());
  const auto events = read_json_lines(dir + "/run/events.jsonl");
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back()["event"], "stop");
  EXPECT_NE(read_file(dir + "/run/serial-umodem.decoded.log").find("rejected $CC\\xFF: malformed"), std::string::npos);
}

// A fault named with bytes that are not UTF-8 (a scenario file in Latin-1): the run is whole.
TEST(InputsEndToEnd, NonUtf8FaultNameInAScenario) {
  const std::string dir = fresh_dir("name");
  std::ofstream(dir + "/latin1.yaml") << "name: s\xe9rie\nfaults:\n  - name: \"d\xe9rive\"\n    kind: drop\n"
                                         "    target: {device: keller}\n    params: {probability: 1.0}\n"
                                         "    trigger: {at_s: 0.5}\n    duration_s: 0.5\n";
  const CommandResult r = run_command(fmt::format(
      "'{}' run --config '{}' --set serial.tty_dir={}/tty --fast --duration 2 --quiet --control none --log-dir {}/run --scenario {}/latin1.yaml",
      lauv_hil(), source_path("config/lauv-serial.yaml"), dir, dir, dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = read_json(dir + "/run/summary.json");
  ASSERT_EQ(summary["faults"].size(), 1u) << summary.dump(2);
  EXPECT_EQ(summary["faults"][0]["name"], "d\\xE9rive");
  EXPECT_EQ(summary["faults"][0]["activations"], 1);
  bool activated = false;
  for (const auto& e : read_json_lines(dir + "/run/events.jsonl"))
    activated |= e["event"] == "fault_on" || e.value("detail", "").find("d\\xE9rive") != std::string::npos;
  EXPECT_TRUE(activated);
}

// One log that cannot be written (truth.csv on /dev/full): an error naming it on stderr, an
// event, the status line's flag, summary.json's log_write_errors and exit status 1.
TEST(InputsEndToEnd, ALogThatCannotBeWrittenFailsTheRunNamingIt) {
  const std::string dir = fresh_dir("full");
  fs::create_directories(dir + "/run");
  fs::create_symlink("/dev/full", dir + "/run/truth.csv");
  const CommandResult r = run_command(fmt::format(
      "'{}' run --config '{}' --set serial.tty_dir={}/tty --fast --duration 3 --control none --log-dir {}/run",
      lauv_hil(), source_path("config/lauv-serial.yaml"), dir, dir));  // (not --quiet: the status line is checked)
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const std::string message = fmt::format("cannot write {}/run/truth.csv: No space left on device", dir);
  EXPECT_NE(r.err.find("lauv-hil: error: " + message), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("LOG WRITE ERRORS 1"), std::string::npos) << r.err;
  const nlohmann::json summary = read_json(dir + "/run/summary.json");
  EXPECT_EQ(summary["log_write_errors"], nlohmann::json::array({message}));
  int write_error_events = 0;
  for (const auto& e : read_json_lines(dir + "/run/events.jsonl"))
    if (e["event"] == "log_write_error") {
      ++write_error_events;
      EXPECT_EQ(e["detail"], message);
    }
  EXPECT_EQ(write_error_events, 1);
}

// The log writer's queue capped at 4 KiB (LAUV_HIL_LOG_QUEUE_BYTES): a fast-mode wake stages
// 100 truth lines (~20 KB) before it hands them over, so most are beyond the cap whatever the
// writer thread does: dropped, and counted on stderr, in summary.json and (if it fit) as an event.
TEST(InputsEndToEnd, LinesBeyondTheLogQueueCapAreDroppedAndCounted) {
  const std::string dir = fresh_dir("queue-cap");
  const CommandResult r = run_command(fmt::format(
      "LAUV_HIL_LOG_QUEUE_BYTES=4096 '{}' run --config '{}' --set serial.tty_dir={}/tty --fast --duration 3 --quiet --control none "
      "--log-dir {}/run",
      lauv_hil(), source_path("config/lauv-serial.yaml"), dir, dir));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::string truth = dir + "/run/truth.csv";
  EXPECT_NE(r.err.find(fmt::format("lauv-hil: warning: {}: the log writer's queue is full (4096 bytes), lines dropped", truth)),
            std::string::npos)
      << r.err;
  const nlohmann::json summary = read_json(dir + "/run/summary.json");
  const auto& dropped = summary["log_lines_dropped"];
  ASSERT_TRUE(dropped.contains(truth)) << summary.dump(2);
  std::ifstream in(truth);
  std::int64_t rows = -1;  // the header
  for (std::string line; std::getline(in, line);) ++rows;
  // Every step's row is in truth.csv or counted as dropped.
  EXPECT_GT(dropped[truth].get<std::int64_t>(), 0);
  EXPECT_GT(rows, 0);
  EXPECT_EQ(rows + dropped[truth].get<std::int64_t>(), summary["steps"].get<std::int64_t>()) << summary.dump(2);
  bool event = false;
  for (const auto& e : read_json_lines(dir + "/run/events.jsonl")) event |= e["event"] == "log_lines_dropped";
  EXPECT_TRUE(event || dropped.contains(dir + "/run/events.jsonl")) << "the drop is neither an event nor counted for events.jsonl";
}

// The whole folder on a 200 KB tmpfs (needs root to mount; skipped otherwise).
TEST(InputsEndToEnd, AFullDiskFailsTheRun) {
  const std::string dir = fresh_dir("tmpfs");
  if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=200k") != 0) GTEST_SKIP() << "cannot mount a tmpfs: " << std::strerror(errno);
  const CommandResult r = run_command(fmt::format(
      "'{}' run --config '{}' --set serial.tty_dir={}/tty --fast --duration 60 --quiet --control none --log-dir {}/run",
      lauv_hil(), source_path("config/lauv-serial.yaml"), dir, dir));
  ::umount2(dir.c_str(), MNT_DETACH);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(fmt::format("lauv-hil: error: cannot write {}/run/truth.csv: No space left on device", dir)), std::string::npos)
      << r.err;
}

TEST(InputsEndToEnd, SimCsvOnAFullDiskExitsOne) {
  const CommandResult r = run_command(fmt::format("'{}' sim --config '{}' --duration 5 --csv /dev/full", lauv_hil(),
                                                  source_path("config/lauv.yaml")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "error: cannot write /dev/full: No space left on device\n");
}

// Every run log is 0644 whatever the umask allows (timing.json/csv used to follow it).
TEST(InputsEndToEnd, EveryRunLogIs0644) {
  const std::string dir = fresh_dir("mode");
  const CommandResult r = run_command(fmt::format(
      "umask 000; '{}' run --config '{}' --set serial.tty_dir={}/tty --fast --duration 1 --quiet --control none --log-dir {}/run",
      lauv_hil(), source_path("config/lauv-serial.yaml"), dir, dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir + "/run")) {
    struct stat st {};
    ASSERT_EQ(::stat(entry.path().c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0644u) << entry.path();
    ++files;
  }
  EXPECT_GE(files, 10);  // can, truth, events, faults, summary, timing x2, serial logs
  EXPECT_TRUE(fs::exists(dir + "/run/timing.json"));
}

// In real time, the events before the first step carry the wall clock, not 0.
TEST(InputsEndToEnd, EventsAtTimeZeroCarryTheWallTime) {
  const std::string dir = fresh_dir("wall");
  const double before = wall_now_s();
  const CommandResult r = run_command(fmt::format(
      "'{}' run --config '{}' --set serial.tty_dir={}/tty --duration 0.3 --quiet --control none --log-dir {}/run", lauv_hil(),
      source_path("config/lauv-serial.yaml"), dir, dir));
  const double after = wall_now_s();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto events = read_json_lines(dir + "/run/events.jsonl");
  ASSERT_FALSE(events.empty());
  int at_zero = 0;
  for (const auto& e : events) {
    EXPECT_GE(e["t_wall"].get<double>(), before) << e.dump();
    EXPECT_LE(e["t_wall"].get<double>(), after) << e.dump();
    at_zero += e["t_sim"] == 0.0 ? 1 : 0;
  }
  EXPECT_GE(at_zero, 2);  // the twins' boot and the bridge's start
}

// --control-tcp takes HOST:PORT, an IPv6 host in brackets; a port picked by the kernel is
// printed even with --quiet and logged; a request with a key twice is refused.
TEST(InputsEndToEnd, ControlTcpAddressesAndDuplicateKeys) {
  const std::string dir = fresh_dir("tcp");
  const std::string base = fmt::format("'{}' run --config '{}' --set serial.tty_dir={}/tty --fast --duration 1 --quiet --control none --log-dir {}/run --overwrite",
                                       lauv_hil(), source_path("config/lauv-serial.yaml"), dir, dir);
  for (const std::string bad : {"127.0.0.1", "127.0.0.1:http", "::1:0", "127.0.0.1:70000"}) {
    const CommandResult r = run_command(base + " --control-tcp '" + bad + "'");
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_NE(r.err.find("--control-tcp"), std::string::npos) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir + "/run/summary.json")) << bad;
  }

  BridgeRunOptions tcp_control = serial_config({"serial.tty_dir=" + dir + "/tty"});
  tcp_control.extra = {"--control", "none", "--control-tcp", "127.0.0.1:0"};
  BridgeRun bridge(ExistingFolder{dir}, tcp_control);
  ASSERT_TRUE(wait_for_text(dir + "/bridge.out", "lauv-hil: control on tcp 127.0.0.1:", 15.0)) << read_file(dir + "/bridge.out");
  std::smatch m;
  const std::string out = read_file(dir + "/bridge.out");
  ASSERT_TRUE(std::regex_search(out, m, std::regex("control on tcp 127\\.0\\.0\\.1:([0-9]+)")));
  const int port = std::stoi(m[1]);
  EXPECT_GT(port, 0);
  EXPECT_TRUE(wait_for_text(dir + "/run/events.jsonl", fmt::format(R"("event":"control_tcp","detail":"127.0.0.1:{}")", port), 5.0));

  const int fd = connect_loopback_tcp(port);
  ASSERT_GE(fd, 0);
  const std::string request = "{\"cmd\":\"status\",\"cmd\":\"pause\"}\n{\"cmd\":\"status\",\"id\":2}\n";
  ASSERT_EQ(::write(fd, request.data(), request.size()), static_cast<ssize_t>(request.size()));
  std::string replies;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::count(replies.begin(), replies.end(), '\n') < 2 && std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buffer[4096];
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) break;
    replies.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  std::istringstream lines(replies);
  std::string first, second;
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_EQ(first, R"({"ok":false,"id":null,"error":"invalid request: key \"cmd\" given twice in one object"})");
  const nlohmann::json status = nlohmann::json::parse(second.empty() ? "{}" : second);
  EXPECT_EQ(status["id"], 2);
  EXPECT_EQ(status["result"]["paused"], false) << second;
  EXPECT_EQ(bridge.stop(), 0) << bridge.output();

  // IPv6 loopback in brackets (where this machine has ::1).
  const int v6 = ::socket(AF_INET6, SOCK_STREAM, 0);
  sockaddr_in6 v6_address{};
  v6_address.sin6_family = AF_INET6;
  v6_address.sin6_addr = in6addr_loopback;
  const bool has_v6 = v6 >= 0 && ::bind(v6, reinterpret_cast<sockaddr*>(&v6_address), sizeof v6_address) == 0;
  if (v6 >= 0) ::close(v6);
  if (!has_v6) GTEST_SKIP() << "no IPv6 loopback here";
  const CommandResult r = run_command(base + " --control-tcp '[::1]:0'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("lauv-hil: control on tcp \\[::1\\]:[1-9][0-9]*\n"))) << r.err;
}

// `jitter` on something that is no capture: a clear error with the line, bounded memory.
TEST(InputsEndToEnd, JitterOnAnEndlessLineStopsAtItsFirstLine) {
  const CommandResult zero = run_command(fmt::format("ulimit -v 400000; '{}' jitter /dev/zero", lauv_hil()));
  EXPECT_EQ(zero.exit_code, 1);
  EXPECT_EQ(zero.err, "lauv-hil jitter: /dev/zero:1: line longer than 4096 bytes: not a candump -l log\n");
  const std::string dir = fresh_dir("jitter");
  std::ofstream(dir + "/long.log") << "(1.000000) vcan0 020#00\n(1.010000) vcan0 020#00\n" << std::string(5000, '0') << "\n";
  const CommandResult long_line = run_command(fmt::format("'{}' jitter {}/long.log --skip-bad", lauv_hil(), dir));
  EXPECT_EQ(long_line.exit_code, 1);
  EXPECT_NE(long_line.err.find(dir + "/long.log:3: line longer than 4096 bytes"), std::string::npos) << long_line.err;
}

// flood with bytes on a serial link, as the README lists it: rate_hz chunks per second.
TEST(InputsEndToEnd, FloodBytesOnASerialLink) {
  const std::string dir = fresh_dir("flood");
  std::ofstream(dir + "/flood.yaml") << "name: babble\nfaults:\n  - name: keller-babble\n    kind: flood\n"
                                        "    target: {device: keller}\n    params: {bytes: \"AA 55\", rate_hz: 10}\n"
                                        "    trigger: {at_s: 0.5}\n    duration_s: 1.0\n";
  const CommandResult r = run_command(fmt::format(
      "'{}' run --config '{}' --set serial.tty_dir={}/tty --fast --duration 3 --quiet --control none --log-dir {}/run --scenario {}/flood.yaml",
      lauv_hil(), source_path("config/lauv-serial.yaml"), dir, dir, dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = read_json(dir + "/run/summary.json");
  ASSERT_EQ(summary["faults"].size(), 1u);
  EXPECT_EQ(summary["faults"][0]["kind"], "flood");
  EXPECT_EQ(summary["faults"][0]["frames_touched"], 10);
  const std::string marks = read_file(dir + "/run/faults.log");
  std::size_t lines = 0;
  for (std::size_t at = marks.find("serial:keller #AA55 tx injected"); at != std::string::npos;
       at = marks.find("serial:keller #AA55 tx injected", at + 1))
    ++lines;
  EXPECT_EQ(lines, 10u) << marks;
  EXPECT_NE(read_file(dir + "/run/serial-keller.log").find("aa 55"), std::string::npos);

  // Without bytes or frame, or with both, it is refused naming the key.
  std::ofstream(dir + "/both.yaml") << "faults:\n  - {name: x, kind: flood, target: {device: keller}, params: {bytes: \"AA\", frame: \"123#00\", rate_hz: 1}}\n";
  const CommandResult both = run_command(fmt::format("'{}' run --config '{}' --set serial.tty_dir={}/tty --fast --duration 1 --quiet --log-dir {}/run2 --scenario {}/both.yaml",
                                                     lauv_hil(), source_path("config/lauv-serial.yaml"), dir, dir, dir));
  EXPECT_EQ(both.exit_code, 2) << both.err;
  EXPECT_NE(both.err.find("flood needs exactly one of frame (CAN) or bytes (serial)"), std::string::npos) << both.err;
}

}  // namespace
}  // namespace lauv::test
