// Drives the NMEA serial twins (GPS, Micro-Modem) in virtual time with nothing but bytes:
// a world with a hand-set vehicle state, a sink that records every write with its time,
// the capture files' records, and a checker that every emitted write is one complete,
// valid sentence.
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "nmea.h"
#include "serial_twin.h"
#include "test_paths.h"
#include "vehicle_fixture.h"

namespace lauv::test::nmea_twins {

namespace nmea = shim::nmea;

struct Written {
  double t_s;
  std::string text;  // exactly the bytes of one write
};

class RecordingByteSink : public shim::TwinOutput, public shim::EventSink {
 public:
  using shim::TwinOutput::write;
  void write(const std::uint8_t* data, std::size_t n, double t_send_s) override {
    writes.push_back({t_send_s, std::string(data, data + n)});
  }
  void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) override {
    events.push_back(fmt::format("{:.3f} {} {} {}", t_s, device, kind, detail));
  }
  // Writes whose sentence address (e.g. "CACFG", "GPVTG") matches.
  std::vector<Written> with_address(const std::string& address) const {
    std::vector<Written> out;
    for (const auto& w : writes)
      if (w.text.compare(1, address.size(), address) == 0 && w.text.size() > address.size() + 1 &&
          (w.text[address.size() + 1] == ',' || w.text[address.size() + 1] == '*'))
        out.push_back(w);
    return out;
  }
  std::vector<Written> between(double t_from, double t_to) const {
    std::vector<Written> out;
    for (const auto& w : writes)
      if (w.t_s >= t_from && w.t_s < t_to) out.push_back(w);
    return out;
  }
  bool has_event(const std::string& kind) const {
    for (const auto& e : events)
      if (e.find(" " + kind + " ") != std::string::npos) return true;
    return false;
  }
  std::size_t count_events(const std::string& kind) const {
    std::size_t n = 0;
    for (const auto& e : events)
      if (e.find(" " + kind + " ") != std::string::npos) ++n;
    return n;
  }
  void clear() { writes.clear(); }
  std::vector<Written> writes;
  std::vector<std::string> events;
};

struct SerialWorld {
  sim::VehicleState truth;
  sim::ActuatorState actuators;
  sim::ActuatorSetpoints setpoints;
  sim::EnvironmentParams environment = lauv_4fin().environment;
  std::vector<shim::AcousticPeer> acoustic_peers;  // the other vehicles' modems (a multi-vehicle world)
  SerialWorld() {
    truth.position_ned_m = sim::Vector3(0, 0, 5);
    actuators.fin_angles_rad.assign(4, 0.0);
    setpoints.fin_angles_rad.assign(4, 0.0);
  }
  shim::DeviceWorld view() { return {truth, actuators, setpoints, environment, acoustic_peers}; }
};

// The bridge's loop: advance every step from t_from (inclusive) to t_to (exclusive).
inline void run(shim::SerialTwin& twin, SerialWorld& world, RecordingByteSink& sink, double t_from, double t_to,
                double dt = 0.01) {
  const long steps = std::lround((t_to - t_from) / dt);
  for (long k = 0; k < steps; ++k) {
    const double t = t_from + static_cast<double>(k) * dt;
    world.truth.time_s = t;
    shim::DeviceWorld w = world.view();
    twin.advance(t, dt, w, sink);
  }
}

inline void send(shim::SerialTwin& twin, SerialWorld& world, const std::string& bytes, double t_s) {
  shim::DeviceWorld w = world.view();
  twin.receive(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), t_s, w);
}

inline void send_bytewise(shim::SerialTwin& twin, SerialWorld& world, const std::string& bytes, double t_s) {
  shim::DeviceWorld w = world.view();
  for (char c : bytes) {
    const auto b = static_cast<std::uint8_t>(c);
    twin.receive(&b, 1, t_s, w);
  }
}

// Every write is exactly one sentence: '$', printable text, "*HH" matching, CR LF, <= 255 bytes.
inline void expect_all_well_formed(const RecordingByteSink& sink) {
  for (const auto& w : sink.writes) {
    SCOPED_TRACE(w.text);
    ASSERT_GE(w.text.size(), 6u);
    EXPECT_LE(w.text.size(), 255u);
    EXPECT_EQ(w.text.front(), '$');
    ASSERT_TRUE(w.text.ends_with("\r\n"));
    const std::string line = w.text.substr(0, w.text.size() - 2);
    EXPECT_EQ(line.find_first_of("\r\n"), std::string::npos);
    const nmea::Line parsed = nmea::parse_line(line);
    EXPECT_EQ(parsed.status, nmea::LineStatus::kValid);
    EXPECT_TRUE(parsed.has_checksum);
    const std::size_t star = line.rfind('*');
    ASSERT_EQ(star + 3, line.size());
    EXPECT_EQ(line.substr(star + 1), nmea::checksum_hex(nmea::checksum(line.substr(1, star - 1))));
  }
}

// One record of a capture file (captures/<dev>.txt).
struct CaptureRecord {
  char section = '?';  // 'A', 'B', 'C', 'D'
  double t_rel_s = 0.0;
  bool from_driver = false;  // D>dev
  std::string bytes;
};

inline std::vector<CaptureRecord> load_capture(const std::string& device) {
  std::ifstream in(source_path("tests/serial/data/" + device + ".txt"));  // copies of the protocol specs' captures
  std::vector<CaptureRecord> records;
  char section = '?';
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("# === ", 0) == 0) {
      section = line[6];
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    CaptureRecord r;
    r.section = section;
    double t_unix = 0.0;
    std::string dir;
    std::size_t n = 0;
    fields >> r.t_rel_s >> t_unix >> dir >> n;
    r.from_driver = dir == "D>dev";
    for (std::size_t i = 0; i < n; ++i) {
      std::string hex;
      fields >> hex;
      r.bytes.push_back(static_cast<char>(std::stoul(hex, nullptr, 16)));
    }
    records.push_back(r);
  }
  return records;
}

// Splits a capture record or a write into its lines (without the line ends).
inline std::vector<std::string> lines_of(const std::string& bytes) {
  std::vector<std::string> out;
  std::string current;
  for (char c : bytes) {
    if (c == '\r' || c == '\n') {
      if (!current.empty()) out.push_back(current);
      current.clear();
    } else {
      current.push_back(c);
    }
  }
  if (!current.empty()) out.push_back(current);
  return out;
}

}  // namespace lauv::test::nmea_twins
