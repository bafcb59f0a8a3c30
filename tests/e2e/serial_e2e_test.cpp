// The serial devices end to end, on pseudo-terminals (no special kernel needed): `lauv-hil run`
// with devices_on: serial as a separate process; the test opens the pty symlinks the way the
// on-board drivers do and talks the devices' own protocols.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <cstdio>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "bridge_facts.h"
#include "bridge_run.h"
#include "child_process.h"
#include "run_command.h"
#include "test_files.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

int open_like_a_driver(const std::string& path, speed_t speed) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY);
    if (fd >= 0) {
      termios t{};
      tcgetattr(fd, &t);
      cfmakeraw(&t);
      cfsetspeed(&t, speed);
      tcsetattr(fd, TCSANOW, &t);
      return fd;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

std::string read_for(int fd, double seconds) {
  std::string out;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 20) > 0) {
      char buf[512];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) out.append(buf, static_cast<size_t>(n));
    }
  }
  return out;
}

// Reads until `done(bytes so far)` holds or timeout_s passes (a generous wait for a fact: a
// loaded host delays the bridge, never the test's verdict).
std::string read_until(int fd, const std::function<bool(const std::string&)>& done, double timeout_s = 20.0) {
  std::string out;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done(out) && std::chrono::steady_clock::now() < end) out += read_for(fd, 0.02);
  return out;
}
std::string read_bytes(int fd, std::size_t n) {
  return read_until(fd, [n](const std::string& s) { return s.size() >= n; });
}

// BROOM: the driver's baud probe (zero bytes) gets a 0x2A-framed answer; the driver closes
// and reopens the port (as DUNE does after the probe) and the link goes on.
void probe_then_actuate_the_broom(const std::string& tty) {
  int broom = open_like_a_driver(tty + "/broom", B115200);
  ASSERT_GE(broom, 0);
  const std::uint8_t zeros[4] = {0, 0, 0, 0};
  ASSERT_EQ(::write(broom, zeros, sizeof zeros), 4);
  const std::string probe_reply = read_bytes(broom, 16);  // "lost synchronization" (4 bytes) for each zero
  ASSERT_FALSE(probe_reply.empty());
  EXPECT_EQ(static_cast<std::uint8_t>(probe_reply[0]), 0x2A);
  ::close(broom);
  broom = open_like_a_driver(tty + "/broom", B115200);
  ASSERT_GE(broom, 0);
  // broom.md vector 11: ACTUATE u = +0.5 (1250 rpm, inverted) -> a 6-byte ACTUATE reply frame.
  const std::uint8_t actuate[] = {0x2A, 0x03, 0x02, 0xC3, 0x6A, 0x82};
  ASSERT_EQ(::write(broom, actuate, sizeof actuate), 6);
  const std::string actuate_reply = read_bytes(broom, 10);
  ASSERT_GE(actuate_reply.size(), 10u);
  EXPECT_EQ(static_cast<std::uint8_t>(actuate_reply[0]), 0x2A);
  EXPECT_EQ(static_cast<std::uint8_t>(actuate_reply[1]), 0x07);
  EXPECT_EQ(static_cast<std::uint8_t>(actuate_reply[2]), 0x02);
  ::close(broom);
}

// Keller at 9600 baud with local echo: F48 `FA 30 04 43` comes back, then the 10-byte reply,
// paced at the baud rate (14 bytes take 14.6 ms). 3DM-GX3 at 115200: a CC poll gets exactly
// the 79-byte reply, never a partial one.
void poll_the_keller_and_the_ahrs(const std::string& tty) {
  const int keller = open_like_a_driver(tty + "/keller", B9600);
  ASSERT_GE(keller, 0);
  const std::uint8_t f48[] = {0xFA, 0x30, 0x04, 0x43};
  ASSERT_EQ(::write(keller, f48, sizeof f48), 4);
  std::string keller_reply = read_bytes(keller, 14);
  keller_reply += read_for(keller, 0.05);  // and nothing after it (sequenced: + has no order)
  ASSERT_EQ(keller_reply.size(), 14u);
  EXPECT_EQ(keller_reply.substr(0, 4), std::string(reinterpret_cast<const char*>(f48), 4));
  EXPECT_EQ(static_cast<std::uint8_t>(keller_reply[4]), 0xFA);
  EXPECT_EQ(static_cast<std::uint8_t>(keller_reply[5]), 0x30);
  ::close(keller);

  // 3DM-GX3 at 115200: a CC poll gets exactly the 79-byte reply, never a partial one.
  const int ahrs = open_like_a_driver(tty + "/ahrs", B115200);
  ASSERT_GE(ahrs, 0);
  const std::uint8_t cc = 0xCC;
  ASSERT_EQ(::write(ahrs, &cc, 1), 1);
  std::string gx3_reply = read_bytes(ahrs, 79);
  gx3_reply += read_for(ahrs, 0.05);  // and nothing after it
  EXPECT_EQ(gx3_reply.size(), 79u);
  ASSERT_FALSE(gx3_reply.empty());
  EXPECT_EQ(static_cast<std::uint8_t>(gx3_reply[0]), 0xCC);
  ::close(ahrs);
}

// The run's logs: summary.json's counts, the traffic and decoded logs, events.jsonl.
void expect_the_run_logs(const std::string& dir, const std::string& nmea) {
  const auto summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  EXPECT_GE(summary["serial"]["broom"]["requests"].get<int>(), 1);
  // At least what the test read from the GPS (a whole epoch, ~180 bytes; the run may have sent more).
  EXPECT_GE(summary["serial"]["gps"]["bytes_out"].get<std::size_t>(), nmea.size());
  EXPECT_GT(nmea.size(), 150u);
  // Traffic logged as timestamped hex, both directions.
  const std::string broom_log = read_file(dir + "/run/serial-broom.log");
  EXPECT_NE(broom_log.find("D>dev    6 2a 03 02 c3 6a 82"), std::string::npos) << broom_log;
  EXPECT_NE(broom_log.find("dev>D"), std::string::npos);
  // Decoded event lines next to each hex log: what the twin understood of every frame and
  // what it answered, with both clocks ("t_sim t_wall D>dev|dev>D text").
  const std::string broom_decoded = read_file(dir + "/run/serial-broom.decoded.log");
  EXPECT_NE(broom_decoded.find(" D>dev stray byte 00 outside a frame\n"), std::string::npos) << broom_decoded;
  EXPECT_NE(broom_decoded.find(" dev>D E1 lost synchronization\n"), std::string::npos);
  EXPECT_NE(broom_decoded.find(" D>dev ACTUATE mode=rpm a=-150 -> +1250 rpm\n"), std::string::npos);
  EXPECT_NE(broom_decoded.find(" dev>D ACTUATE reply "), std::string::npos);
  const std::string keller_decoded = read_file(dir + "/run/serial-keller.decoded.log");
  EXPECT_NE(keller_decoded.find(" D>dev F48 initialise (address 250)\n"), std::string::npos) << keller_decoded;
  EXPECT_NE(keller_decoded.find(" dev>D F48 reply class 5 group 20 firmware 10/20 STAT 0\n"), std::string::npos);
  const std::string ahrs_decoded = read_file(dir + "/run/serial-ahrs.decoded.log");
  EXPECT_NE(ahrs_decoded.find(" D>dev CC poll\n"), std::string::npos) << ahrs_decoded;
  EXPECT_NE(ahrs_decoded.find(" dev>D CC accel=("), std::string::npos);
  const std::string gps_decoded = read_file(dir + "/run/serial-gps.decoded.log");
  EXPECT_NE(gps_decoded.find(" dev>D $GPZDA 2026-12-13 "), std::string::npos) << gps_decoded;
  EXPECT_NE(gps_decoded.find(" dev>D $PUBX,00 "), std::string::npos);
  // Every line: t_sim (6 decimals), t_wall (Unix, 6 decimals), direction, text.
  std::istringstream lines(broom_decoded);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("# t_sim[s] t_unix dir text", 0), 0u) << line;
  int decoded_lines = 0;
  while (std::getline(lines, line)) {
    double t_sim = -1, t_wall = -1;
    char direction[8] = {};
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf %7s", &t_sim, &t_wall, direction), 3) << line;
    EXPECT_GE(t_sim, 0.0) << line;
    EXPECT_GT(t_wall, 1.6e9) << line;
    EXPECT_TRUE(std::string(direction) == "D>dev" || std::string(direction) == "dev>D") << line;
    ++decoded_lines;
  }
  EXPECT_GE(decoded_lines, 6);
  const std::string events = read_file(dir + "/run/events.jsonl");
  EXPECT_NE(events.find("port_opened"), std::string::npos);
  EXPECT_NE(events.find("port_closed"), std::string::npos);
}

TEST(SerialEndToEnd, DriversOnPtysGetTheDevicesReplies) {
  const std::string dir = ::testing::TempDir() + "/lauv-e2e-serial";
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string tty = dir + "/tty";
  BridgeRun bridge(ExistingFolder{dir}, serial_on({"serial.tty_dir=" + tty}));

  // GPS (57600 on the vehicle): the NMEA cycle every second, $GPVTG, $GPZDA, $PUBX,00.
  const int gps = open_like_a_driver(tty + "/gps", B57600);
  ASSERT_GE(gps, 0) << read_file(dir + "/bridge.out");
  // One whole cycle, from a $GPVTG to the $PUBX,00 after it.
  const std::string nmea = read_until(gps, [](const std::string& s) {
    const auto vtg = s.find("$GPVTG,");
    const auto pubx = vtg == std::string::npos ? vtg : s.find("$PUBX,00,", vtg);
    return pubx != std::string::npos && s.find("\r\n", pubx) != std::string::npos;
  });
  EXPECT_NE(nmea.find("$GPVTG,"), std::string::npos) << nmea;
  EXPECT_NE(nmea.find("$GPZDA,"), std::string::npos) << nmea;
  EXPECT_NE(nmea.find("$PUBX,00,"), std::string::npos) << nmea;
  EXPECT_LT(nmea.find("$GPVTG,"), nmea.find("$GPZDA,"));

  // BROOM: the driver's baud probe (zero bytes) gets a 0x2A-framed answer; the driver closes
  // and reopens the port (as DUNE does after the probe) and the link goes on.
  ASSERT_NO_FATAL_FAILURE(probe_then_actuate_the_broom(tty));
  ::close(gps);
  ASSERT_NO_FATAL_FAILURE(poll_the_keller_and_the_ahrs(tty));
  EXPECT_EQ(bridge.stop(), 0) << bridge.output();
  ASSERT_NO_FATAL_FAILURE(expect_the_run_logs(dir, nmea));
}

// A driver that writes the moment it has opened the port (as DUNE's drivers do) gets its reply.
// Found on a fresh machine under load: the pty's open was reported after the bytes, and the
// "reopen" it caused at the next step discarded the reply queued for them. The reply latency
// at its maximum (50 ms, five steps) leaves a step between request and reply every time.
TEST(SerialEndToEnd, BytesWrittenRightAfterTheOpenAreAnswered) {
  const std::string dir = lauv::test::fresh_test_dir("lauv-e2e-serial-open-write");
  const std::string tty = dir + "/tty";
  BridgeRun bridge(ExistingFolder{dir}, serial_on({"serial.tty_dir=" + tty, "serial.devices.keller.reply_latency_s=0.05"}));
  // Past the Keller's boot (it ignores the line while it boots): the daemon's virtual time.
  ASSERT_TRUE(wait_for_sim_time(dir + "/run", 1.0, 60.0)) << read_file(dir + "/bridge.out");

  for (int attempt = 0; attempt < 5; ++attempt) {
    const int keller = open_like_a_driver(tty + "/keller", B9600);
    ASSERT_GE(keller, 0);
    const std::uint8_t f48[] = {0xFA, 0x30, 0x04, 0x43};
    ASSERT_EQ(::write(keller, f48, sizeof f48), 4);
    // The echo and the whole 10-byte F48 reply.
    const std::string reply = read_bytes(keller, 14);
    ::close(keller);
    ASSERT_EQ(reply.size(), 14u) << "attempt " << attempt << "\n" << read_file(dir + "/run/serial-keller.log");
    EXPECT_EQ(static_cast<std::uint8_t>(reply[4]), 0xFA);
    EXPECT_EQ(static_cast<std::uint8_t>(reply[5]), 0x30);
  }
  EXPECT_EQ(bridge.stop(), 0);
}

}  // namespace
}  // namespace lauv::test
