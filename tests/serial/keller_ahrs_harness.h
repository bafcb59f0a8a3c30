// Drives the Keller and 3DM-GX3 serial twins in virtual time with nothing but bytes: a world
// with a hand-set truth, a sink that records what the twin writes and when, hex helpers and
// a reader for the annotated captures in /work/shared/protocols/captures/.
#pragma once

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "serial_twin.h"
#include "test_paths.h"
#include "vehicle_fixture.h"

namespace lauv::test {

using Bytes = std::vector<std::uint8_t>;

inline Bytes hex(const std::string& text) {
  Bytes out;
  std::istringstream in(text);
  std::string token;
  while (in >> token) out.push_back(static_cast<std::uint8_t>(std::stoul(token, nullptr, 16)));
  return out;
}

inline std::string to_hex(const Bytes& bytes) {
  std::string s;
  for (const auto b : bytes) s += fmt::format("{}{:02X}", s.empty() ? "" : " ", b);
  return s;
}

inline Bytes cat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

struct Written {
  double t_s;
  Bytes bytes;
};

class ByteRecorder : public shim::TwinOutput, public shim::EventSink {
 public:
  using shim::TwinOutput::write;
  void write(const std::uint8_t* data, std::size_t n, double t_send_s) override {
    writes.push_back({t_send_s, Bytes(data, data + n)});
  }
  void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) override {
    events.push_back(fmt::format("{:.3f} {} {} {}", t_s, device, kind, detail));
  }
  Bytes all() const {
    Bytes out;
    for (const auto& w : writes) out.insert(out.end(), w.bytes.begin(), w.bytes.end());
    return out;
  }
  bool has_event(const std::string& kind) const {
    for (const auto& e : events)
      if (e.find(" " + kind + " ") != std::string::npos) return true;
    return false;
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
  SerialWorld() {
    actuators.fin_angles_rad.assign(4, 0.0);
    setpoints.fin_angles_rad.assign(4, 0.0);
  }
  shim::DeviceWorld view() { return {truth, actuators, setpoints, environment}; }
  void set_attitude(double phi_rad, double theta_rad, double psi_rad) {
    truth.euler = {phi_rad, theta_rad, psi_rad};
    truth.body_to_earth = sim::rotation_from_euler(truth.euler);
  }
};

// Steps the twin's clock from t_from to t_to as the bridge does (advance every dt).
inline void run(shim::SerialTwin& twin, SerialWorld& world, ByteRecorder& sink, double t_from, double t_to,
                double dt = 0.01) {
  for (double t = t_from; t < t_to - 1e-9; t += dt) {
    world.truth.time_s = t;
    shim::DeviceWorld w = world.view();
    twin.advance(t, dt, w, sink);
  }
}

// Writes `request` at t_s (in one piece) and returns what the twin sends within window_s.
inline std::vector<Written> exchange_writes(shim::SerialTwin& twin, SerialWorld& world, ByteRecorder& sink,
                                            const Bytes& request, double t_s, double window_s = 0.05) {
  sink.clear();
  shim::DeviceWorld w = world.view();
  twin.receive(request.data(), request.size(), t_s, w);
  run(twin, world, sink, t_s, t_s + window_s);
  return sink.writes;
}

inline Bytes exchange(shim::SerialTwin& twin, SerialWorld& world, ByteRecorder& sink, const Bytes& request, double t_s,
                      double window_s = 0.05) {
  exchange_writes(twin, world, sink, request, t_s, window_s);
  return sink.all();
}

// One line of an annotated capture: "t_rel t_unix dir nbytes hex... |ascii|".
struct CaptureLine {
  char section = '?';  // 'A', 'B' or 'C'
  double t_s = 0.0;
  bool from_driver = false;  // "D>dev"
  Bytes bytes;
};

inline std::vector<CaptureLine> read_capture(const std::string& device) {
  std::ifstream in(source_path("tests/serial/data/" + device + ".txt"));  // copies of the protocol specs' captures
  EXPECT_TRUE(in.good()) << "capture " << device << " missing";
  std::vector<CaptureLine> lines;
  std::string line;
  char section = '?';
  while (std::getline(in, line)) {
    if (line.rfind("# ===", 0) == 0) {
      section = line.size() > 6 ? line[6] : '?';
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line.substr(0, line.find('|')));
    CaptureLine c;
    double t_unix = 0.0;
    std::string dir;
    std::size_t n = 0;
    fields >> c.t_s >> t_unix >> dir >> n;
    c.section = section;
    c.from_driver = dir == "D>dev";
    std::string byte;
    while (fields >> byte) c.bytes.push_back(static_cast<std::uint8_t>(std::stoul(byte, nullptr, 16)));
    EXPECT_EQ(c.bytes.size(), n) << line;
    lines.push_back(c);
  }
  return lines;
}

}  // namespace lauv::test
