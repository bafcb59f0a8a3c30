// The twins' decoded event lines: one per complete frame or sentence the driver sent (what
// the twin understood, or why it rejected it) and one per reply (what it answered, with
// the physical values). Spec vectors in, exact lines out; and the bridge's line format.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "broom_twin.h"
#include "keller_twin.h"
#include "logging/serial_traffic_log.h"
#include "micromodem_twin.h"
#include "microstrain_3dm_gx3_twin.h"
#include "nmea_gps_twin.h"
#include "scrtv4_twin.h"
#include "serial_bench.h"
#include "vehicle_fixture.h"

namespace lauv::test {
namespace {

struct Line {
  double t_s;
  bool from_driver;
  std::string text;
};

// The bench's port, whose decoded lines (the twin's requests, the replies as they go out) are kept here.
class Recorder : public shim::DecodedSink, public RecordingSink {
 public:
  Recorder() { decoded_sink = this; }
  void decoded(double t_s, bool from_driver, std::string_view text) override {
    lines.push_back({t_s, from_driver, std::string(text)});
  }
  // "D> text" / "<D text", in order.
  std::vector<std::string> texts() const {
    std::vector<std::string> out;
    for (const auto& l : lines) out.push_back((l.from_driver ? "D> " : "<D ") + l.text);
    return out;
  }
  std::vector<Line> lines;
};

Bytes ascii(const std::string& text) { return Bytes(text.begin(), text.end()); }

// The number printed right after `key` in a decoded line (NaN if the key is missing).
double number_after(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + at + key.size(), nullptr);
}

// Feeds bytes at t_s and runs the twin one 10 ms step.
void exchange(shim::SerialTwin& twin, SerialWorld& world, Recorder& rec, const Bytes& bytes, double t_s) {
  shim::DeviceWorld w = world.view();
  twin.set_output(&rec);
  if (!bytes.empty()) twin.receive(bytes.data(), bytes.size(), t_s, w);
  advance(twin, rec, t_s, 0.01, w);
}

TEST(DecodedLines, NoSinkNoLinesAndSameBytes) {
  // Decoding must not change what the twin sends.
  SerialWorld world;
  Recorder with, without;
  shim::BroomTwin a(shim::BroomParams{}, &with), b(shim::BroomParams{}, &without);
  a.set_decoded_sink(&with);
  for (auto* twin : {&a, &b}) {
    Recorder& r = twin == &a ? with : without;
    exchange(*twin, world, r, {}, 0.5);
    exchange(*twin, world, r, hex("2A 03 02 C3 6A 82"), 0.51);
  }
  EXPECT_EQ(with.all(), without.all());
  EXPECT_TRUE(without.lines.empty());
  EXPECT_FALSE(with.lines.empty());
}

TEST(DecodedLines, Broom) {
  SerialWorld world;
  Recorder rec;
  shim::BroomTwin twin(shim::BroomParams{}, &rec);
  twin.set_decoded_sink(&rec);
  exchange(twin, world, rec, {}, 0.5);                          // booted
  exchange(twin, world, rec, hex("00"), 0.50);                  // baud probe byte
  exchange(twin, world, rec, hex("2A 01 00 AB"), 0.51);         // VERSION
  exchange(twin, world, rec, hex("2A 01 03 A8"), 0.52);         // general config read
  world.actuators.propeller_rpm = 1250.0;                        // the motor at speed
  exchange(twin, world, rec, hex("2A 03 02 C3 6A 82"), 0.53);   // vector 11: u = +0.5
  exchange(twin, world, rec, hex("2A 02 01 00 A9"), 0.54);      // STATE request
  exchange(twin, world, rec, hex("2A 03 02 C3 6A 83"), 0.55);   // bad checksum
  const auto t = rec.texts();
  ASSERT_GE(t.size(), 11u) << fmt::format("{}", fmt::join(t, "\n"));
  EXPECT_EQ(t[0], "D> stray byte 00 outside a frame");
  EXPECT_EQ(t[1], "<D E1 lost synchronization");
  EXPECT_EQ(t[2], "D> VERSION request");
  EXPECT_EQ(t[3], "<D VERSION 1.2.0");
  EXPECT_EQ(t[4], "D> CONFIG general read");
  EXPECT_EQ(t[5], "<D CONFIG general = 00 1E 55 4B 64 32");
  EXPECT_EQ(t[6], "D> ACTUATE mode=rpm a=-150 -> +1250 rpm");
  // Vector 14's values: 12.0 V, 1.5 A, raw -1500 -> DUNE 1250 rpm.
  EXPECT_EQ(t[7], "<D ACTUATE reply 12.000 V 1.500 A speed -1500 -> +1250 rpm");
  EXPECT_EQ(t[8], "D> STATE request ack=0x00");
  EXPECT_EQ(t[9].rfind("<D STATE errors=0x00 MCU ", 0), 0u) << t[9];
  EXPECT_NE(t[9].find("MCU 3.300 V bridge 29."), std::string::npos) << t[9];
  EXPECT_EQ(t[10], "D> rejected: bad checksum 83 (expected 82) on CMD 02 with 2 payload bytes");
  EXPECT_EQ(t[11], "<D E5 invalid checksum");
  // The reply line carries the time the reply starts (request + 1 ms latency).
  EXPECT_NEAR(rec.lines[7].t_s, 0.531, 1e-9);
  EXPECT_NEAR(rec.lines[6].t_s, 0.53, 1e-9);
}

TEST(DecodedLines, Scrtv4) {
  SerialWorld world;
  Recorder rec;
  shim::Scrtv4Twin twin(shim::Scrtv4Params{}, 1, &rec);
  twin.set_decoded_sink(&rec);
  exchange(twin, world, rec, {}, 0.5);
  exchange(twin, world, rec, hex("2A 01 0C A7"), 0.50);  // CHECK_FUSES
  exchange(twin, world, rec, hex("2A 01 02 A9"), 0.51);  // PARAMS_CON
  exchange(twin, world, rec, hex("2A 01 04 AF"), 0.52);  // PARAMS_EFF
  exchange(twin, world, rec, hex("2A 03 09 01 7D DC"), 0.53);  // vector 11: servo 1 +10 deg
  world.actuators.fin_angles_rad = {0.0, 10.0 / 57.29577951308232, 0.0, 0.0};
  exchange(twin, world, rec, hex("2A 02 01 0A A3"), 0.54);  // STATE rate 10
  exchange(twin, world, rec, {}, 0.55);
  const auto t = rec.texts();
  ASSERT_GE(t.size(), 9u) << fmt::format("{}", fmt::join(t, "\n"));
  EXPECT_EQ(t[0], "D> CHECK_FUSES request");
  EXPECT_EQ(t[1], "<D CHECK_FUSES ok");
  EXPECT_EQ(t[2], "D> PARAMS_CON request");
  EXPECT_EQ(t[3], "<D PARAMS_CON 50 Hz 20000 ticks R=200");
  EXPECT_EQ(t[4], "D> PARAMS_EFF request");
  EXPECT_EQ(t[5], "<D PARAMS_EFF E-=40/40/40/40 E+=40/40/40/40 deg");
  EXPECT_EQ(t[6], "D> SERVO_SET servo 1 demand 125 -> device +10.0 deg, fin +10.0 deg");
  EXPECT_EQ(t[7], "D> STATE rate 10 Hz");
  // STATE with servo 1 at +10 deg: P = 50, DUNE reads fin 1 at +10 deg.
  EXPECT_EQ(t[8].rfind("<D STATE P=40/50/40/40 deg -> fin +0/+10/+0/+0 deg, ", 0), 0u) << t[8];
}

TEST(DecodedLines, Keller) {
  SerialWorld world;
  world.truth.position_ned_m = sim::Vector3(0, 0, 5);
  Recorder rec;
  shim::KellerTwin twin(shim::KellerParams{}, lauv_4fin().sensors.depth, world.environment, 7, &rec);
  twin.set_decoded_sink(&rec);
  exchange(twin, world, rec, {}, 0.2);
  exchange(twin, world, rec, hex("FA 49 01 A1 A7"), 0.20);  // before F48: exception 32
  exchange(twin, world, rec, hex("FA 30 04 43"), 0.30);     // F48
  exchange(twin, world, rec, hex("FA 45 E3 82"), 0.40);     // F69
  exchange(twin, world, rec, hex("FA 49 01 A1 A7"), 0.50);  // F73 P1
  exchange(twin, world, rec, hex("FA 49 04 A2 67"), 0.60);  // F73 TOB1
  exchange(twin, world, rec, hex("FA 49 01 A1 A6"), 0.70);  // bad CRC
  exchange(twin, world, rec, {}, 0.80);                     // line idle: the bad frame is dropped
  const auto t = rec.texts();
  ASSERT_GE(t.size(), 11u) << fmt::format("{}", fmt::join(t, "\n"));
  EXPECT_EQ(t[0], "D> rejected F73: not initialised (no F48 since power-on)");
  EXPECT_EQ(t[1], "<D F73 exception 32");
  EXPECT_EQ(t[2], "D> F48 initialise (address 250)");
  EXPECT_EQ(t[3], "<D F48 reply class 5 group 20 firmware 10/20 STAT 0");
  EXPECT_EQ(t[4], "D> F69 serial number read");
  EXPECT_EQ(t[5], "<D F69 reply SN 123456");
  EXPECT_EQ(t[6], "D> F73 ch1 P1 read");
  // Unzeroed absolute sensor at 5 m, level: 1.01325 bar + 5 m of water in DUNE's terms
  // (1025 kg/m^3 x 9.80665) = 1.51584 bar, 15.080 m; noise 20 Pa (2 mm).
  EXPECT_EQ(t[7].rfind("<D F73 reply P1=", 0), 0u) << t[7];
  EXPECT_NEAR(number_after(t[7], "P1="), 1.51584, 0.0008) << t[7];
  EXPECT_NEAR(number_after(t[7], "bar ("), 15.080, 0.008) << t[7];
  EXPECT_EQ(t[8], "D> F73 ch4 TOB1 read");
  // Water at 5 m: 18 - 0.05 x 5 = 17.75 degC (noise 0.01).
  EXPECT_NEAR(number_after(t[9], "<D F73 reply TOB1="), 17.75, 0.05) << t[9];
  EXPECT_EQ(t[10], "D> rejected F73 frame: bad CRC or truncated, no reply");
}

TEST(DecodedLines, Gx3) {
  SerialWorld world;
  Recorder rec;
  shim::Microstrain3dmGx3Twin twin(shim::Microstrain3dmGx3Params{}, lauv_4fin().sensors.ahrs, world.environment, 3, &rec);
  twin.set_decoded_sink(&rec);
  exchange(twin, world, rec, {}, 0.6);
  exchange(twin, world, rec, hex("E9"), 0.60);
  exchange(twin, world, rec, hex("E5 00 04 00"), 0.61);
  exchange(twin, world, rec, hex("CC"), 0.62);
  exchange(twin, world, rec, hex("FE 9E 3B"), 0.63);  // wrong confirmation
  const auto t = rec.texts();
  ASSERT_GE(t.size(), 7u) << fmt::format("{}", fmt::join(t, "\n"));
  EXPECT_EQ(t[0], "D> E9 firmware version read");
  EXPECT_EQ(t[1], "<D E9 reply firmware 1130");
  EXPECT_EQ(t[2], "D> E5 EEPROM read 0x0400");
  EXPECT_EQ(t[3], "<D E5 reply 0x0400 = 0x0000");
  EXPECT_EQ(t[4], "D> CC poll");
  // Level at rest, heading north: about (0, 0, -1) g; yaw is magnetic (declination -1.1 deg).
  EXPECT_EQ(t[5].rfind("<D CC accel=(", 0), 0u) << t[5];
  EXPECT_NE(t[5].find(" g rate=("), std::string::npos) << t[5];
  EXPECT_NEAR(number_after(t[5], "accel=("), 0.0, 0.01) << t[5];
  EXPECT_NEAR(number_after(t[5], "euler=("), 0.0, 0.6) << t[5];  // roll, deg (noise 0.1 deg)
  EXPECT_NE(t[5].find(" G euler=("), std::string::npos) << t[5];
  EXPECT_NE(t[5].find(" deg timer=38750"), std::string::npos) << t[5];  // 0.62 s since power-on at 62.5 kHz
  EXPECT_EQ(t[6], "D> rejected FE: wrong confirmation bytes, no reply");
}

TEST(DecodedLines, MicroModem) {
  SerialWorld world;
  world.environment.lbl_beacons = {{0, sim::Vector3(300, 0, 0)}};
  Recorder rec;
  shim::MicroModemTwin twin(shim::MicroModemParams{}, 5, &rec);
  twin.set_decoded_sink(&rec);
  for (double t = 0.0; t < 0.6; t += 0.01) exchange(twin, world, rec, {}, t);
  rec.lines.clear();
  exchange(twin, world, rec, ascii("$CCCFG,SRC,1*31\r\n"), 1.0);
  for (double t = 1.01; t < 1.1; t += 0.01) exchange(twin, world, rec, {}, t);
  exchange(twin, world, rec, ascii("$CCPNT,26000,5,5,2000,25000,0,0,0,1\r\n"), 2.0);
  for (double t = 2.01; t < 4.2; t += 0.01) exchange(twin, world, rec, {}, t);
  exchange(twin, world, rec, ascii("$CACFG,SRC,1*34\r\n"), 5.0);
  exchange(twin, world, rec, {}, 5.02);
  std::vector<std::string> t;
  for (const auto& s : rec.texts())
    if (s.find("CAREV") == std::string::npos) t.push_back(s);  // heartbeats come at their own pace
  ASSERT_GE(t.size(), 7u) << fmt::format("{}", fmt::join(t, "\n"));
  EXPECT_EQ(t[0], "D> $CCCFG,SRC,1*31 config SRC=1");
  EXPECT_EQ(t[1], "<D $CACFG,SRC,1 config echo");
  EXPECT_EQ(t[2], "D> $CCPNT,26000,5,5,2000,25000,0,0,0,1 ping transponders at 25000/0/0/0 Hz (query 26000 Hz), listen 2000 ms");
  EXPECT_EQ(t[3], "<D $SNPNT,26000,5,5,2000,25000,0,0,0,1 ping accepted");
  // 300 m away: one-way 0.2000 s -> DUNE's 300.0 m (timing noise 20 us -> +-0.1 m at most here).
  EXPECT_EQ(t[4].rfind("<D $SNTTA,0.2", 0), 0u) << t[4];
  EXPECT_NE(t[4].find("ranges 300."), std::string::npos) << t[4];
  EXPECT_NE(t[4].find("/-/-/- m"), std::string::npos) << t[4];
  EXPECT_EQ(t[5], "D> rejected $CACFG,SRC,1*34: bad checksum");
  EXPECT_EQ(t[6], "<D $CAERR,000005,NMEA,3,Bad checksum error report");
}

TEST(DecodedLines, Gps) {
  SerialWorld world;
  Recorder rec;
  shim::NmeaGpsTwin twin(shim::NmeaGpsParams{}, lauv_4fin().sensors.gps, world.environment, 9, &rec);
  twin.set_decoded_sink(&rec);
  exchange(twin, world, rec, ascii("$PUBX,40,VTG,0,0,0,1,0,0\r\n$PUBX,40,ZDA,0,0,0,1,0,0*45\r\n$PUBX,40,GGA,0,0,0,0,0,1*5A\r\n"), 0.0);
  for (double t = 0.01; t < 1.2; t += 0.01) exchange(twin, world, rec, {}, t);  // afloat at 0 m: no fix yet (3 s)
  const auto t = rec.texts();
  ASSERT_GE(t.size(), 6u) << fmt::format("{}", fmt::join(t, "\n"));
  EXPECT_EQ(t[0], "D> $PUBX,40,VTG,0,0,0,1,0,0 rate VTG: DDC 0 USART1 0 USART2 0 USB 1 SPI 0 (rates ignored)");
  EXPECT_EQ(t[1], "D> $PUBX,40,ZDA,0,0,0,1,0,0*45 rate ZDA: DDC 0 USART1 0 USART2 0 USB 1 SPI 0 (rates ignored)");
  EXPECT_EQ(t[2], "D> rejected $PUBX,40,GGA,0,0,0,0,0,1*5A: bad checksum");
  EXPECT_EQ(t[3], "<D $GPVTG no fix (empty)");
  EXPECT_EQ(t[4], "<D $GPZDA 2026-12-13 000001.00");
  EXPECT_EQ(t[5], "<D $PUBX,00 no fix (NF, 0 satellites)");
  // After 3 s dry the fix: position at the origin.
  for (double tt = 1.2; tt < 5.2; tt += 0.01) exchange(twin, world, rec, {}, tt);
  bool fix_seen = false;
  for (const auto& s : rec.texts())
    if (s.rfind("<D $PUBX,00 fix G3 lat 41.18", 0) == 0 && s.find(" 9 satellites") != std::string::npos) fix_seen = true;
  EXPECT_TRUE(fix_seen) << fmt::format("{}", fmt::join(rec.texts(), "\n"));
}

TEST(DecodedLines, BridgeLineFormat) {
  // Same clock columns as the hex traffic log: t_sim (11.6), t_wall (.6), direction.
  EXPECT_EQ(bridge::serial_decoded_line(12.5, 1797120012.25, true, "F73 ch1 P1 read"),
            "  12.500000 1797120012.250000 D>dev F73 ch1 P1 read\n");
  EXPECT_EQ(bridge::serial_decoded_line(0.001, 1.0, false, "VERSION 1.2.0"), "   0.001000 1.000000 dev>D VERSION 1.2.0\n");
}

}  // namespace
}  // namespace lauv::test
