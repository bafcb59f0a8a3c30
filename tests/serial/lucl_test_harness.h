// Drives the LUCL twins (BROOM, SCRTv4) in virtual time with nothing but bytes: a hand-set
// world, a sink recording what the twin writes and when, an independent strict check of
// the device's byte stream, and a reader for the annotated captures.
#pragma once

#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "actuator_dynamics.h"
#include "device_world.h"
#include "serial_twin.h"
#include "test_paths.h"
#include "vehicle_fixture.h"

namespace lauv::test::lucl_test {

using Bytes = std::vector<std::uint8_t>;

// "2A 01 00 AB" (spaces optional) -> bytes.
inline Bytes hex(std::string_view text) {
  Bytes out;
  int nibbles = 0;
  unsigned value = 0;
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) continue;
    const int d = std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : std::tolower(static_cast<unsigned char>(c)) - 'a' + 10;
    if (d < 0 || d > 15) throw std::invalid_argument(fmt::format("not hex: '{}'", text));
    value = value * 16 + static_cast<unsigned>(d);
    if (++nibbles == 2) {
      out.push_back(static_cast<std::uint8_t>(value));
      nibbles = 0;
      value = 0;
    }
  }
  if (nibbles != 0) throw std::invalid_argument(fmt::format("odd hex: '{}'", text));
  return out;
}

inline std::string hex_of(const Bytes& b) {
  std::string s;
  for (std::size_t i = 0; i < b.size(); ++i) s += (i == 0 ? "" : " ") + fmt::format("{:02X}", b[i]);
  return s;
}

inline Bytes concat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

struct Written {
  double t_s;
  Bytes bytes;
};

class RecordingByteSink : public shim::TwinOutput, public shim::EventSink {
 public:
  using shim::TwinOutput::write;
  void write(const std::uint8_t* data, std::size_t n, double t_send_s) override {
    writes.push_back({t_send_s, Bytes(data, data + n)});
  }
  void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) override {
    events.push_back(fmt::format("{:.3f} {} {} {}", t_s, device, kind, detail));
  }
  bool has_event(const std::string& kind) const {
    for (const auto& e : events)
      if (e.find(" " + kind + " ") != std::string::npos) return true;
    return false;
  }
  Bytes bytes_since(std::size_t mark) const {
    Bytes out;
    for (std::size_t i = mark; i < writes.size(); ++i) out.insert(out.end(), writes[i].bytes.begin(), writes[i].bytes.end());
    return out;
  }
  // The twin's set-point changes land here (the bench's world), as the bridge applies them.
  void set_setpoints(const shim::SetpointChange& change, double) override {
    if (setpoints != nullptr) shim::apply(change, *setpoints);
  }
  std::vector<Written> writes;
  std::vector<std::string> events;
  sim::ActuatorSetpoints* setpoints = nullptr;
};

// A vehicle at 5 m depth, at rest, four fins centred.
struct SerialWorld {
  sim::VehicleState truth;
  sim::ActuatorState actuators;
  sim::ActuatorSetpoints setpoints;
  sim::EnvironmentParams environment;
  SerialWorld() {
    truth.position_ned_m = sim::Vector3(0, 0, 5);
    actuators.fin_angles_rad.assign(4, 0.0);
    setpoints.fin_angles_rad.assign(4, 0.0);
  }
  // Water at exactly `degC` at every depth.
  void set_water_temperature(double degC) {
    environment.surface_temperature_degC = degC;
    environment.temperature_gradient_degC_per_m = 0.0;
  }
  shim::DeviceWorld view() { return {truth, actuators, setpoints, environment}; }
};

// One complete frame as a strict host would read it.
struct CheckedFrame {
  std::uint8_t cmd;
  Bytes payload;
  Bytes raw;
};

// Independent of the twin's encoder: every byte must belong to a well-formed frame
// (sync, SIZE 1..127, correct checksum), and the stream must end on a frame boundary.
inline std::vector<CheckedFrame> strict_frames(const Bytes& s, std::string* problem = nullptr) {
  std::vector<CheckedFrame> out;
  std::size_t i = 0;
  const auto fail = [&](const std::string& why) {
    if (problem != nullptr) *problem = fmt::format("at byte {}: {}", i, why);
    return out;
  };
  while (i < s.size()) {
    if (s[i] != 0x2A) return fail(fmt::format("{:02X} outside a frame", s[i]));
    if (i + 1 >= s.size()) return fail("frame cut after the sync byte");
    const std::size_t size = s[i + 1];
    if (size == 0 || size > 127) return fail(fmt::format("SIZE {}", size));
    const std::size_t total = size + 3;
    if (i + total > s.size()) return fail("frame cut short");
    std::uint8_t x = 0;
    for (std::size_t k = i; k < i + total - 1; ++k) x = static_cast<std::uint8_t>(x ^ s[k]);
    if ((x | 0x80) != s[i + total - 1]) return fail("bad checksum");
    out.push_back({s[i + 2], Bytes(s.begin() + static_cast<long>(i) + 3, s.begin() + static_cast<long>(i + total) - 1),
                   Bytes(s.begin() + static_cast<long>(i), s.begin() + static_cast<long>(i + total))});
    i += total;
  }
  if (problem != nullptr) problem->clear();
  return out;
}

// Runs a twin on the bridge's 10 ms grid: bytes from the driver arrive at the current
// step's time, then the twin advances through that step.
class Bench {
 public:
  explicit Bench(shim::SerialTwin& twin, double t0_s = 1.0, double dt_s = 0.01) : twin_(twin), t0_s_(t0_s), dt_s_(dt_s) {}
  double now() const { return t0_s_ + static_cast<double>(steps_) * dt_s_; }
  double dt() const { return dt_s_; }
  void send(const Bytes& bytes) {
    connect();
    shim::DeviceWorld w = world.view();
    twin_.receive(bytes.data(), bytes.size(), now(), w);
  }
  void send_each_byte(const Bytes& bytes) {
    connect();
    for (std::uint8_t b : bytes) {
      shim::DeviceWorld w = world.view();
      twin_.receive(&b, 1, now(), w);
    }
  }
  void step() {
    connect();
    world.truth.time_s = now();
    shim::DeviceWorld w = world.view();
    twin_.advance(now(), dt_s_, w, sink);
    ++steps_;
  }
  void run(double seconds) {
    const auto n = static_cast<long>(std::llround(seconds / dt_s_));
    for (long k = 0; k < n; ++k) step();
  }
  // Steps until the grid time reaches t_s (the step containing t_s starts then).
  void run_until(double t_s) {
    while (now() + dt_s_ <= t_s + 1e-9) step();
  }
  // The request, then one step: what the device answered (its latency is below 10 ms).
  Bytes exchange(const Bytes& request) {
    const std::size_t mark = sink.writes.size();
    send(request);
    step();
    return sink.bytes_since(mark);
  }
  // Lets a motor/servo model move the actuators between steps (the physics' job).
  template <class Physics>
  void run_with_physics(double seconds, Physics&& physics) {
    const auto n = static_cast<long>(std::llround(seconds / dt_s_));
    for (long k = 0; k < n; ++k) {
      physics(world, dt_s_);
      step();
    }
  }

  SerialWorld world;
  RecordingByteSink sink;

 private:
  void connect() {
    sink.setpoints = &world.setpoints;
    twin_.set_setpoint_output(&sink);
  }
  shim::SerialTwin& twin_;
  double t0_s_;
  double dt_s_;
  long steps_ = 0;
};

// The shipped vehicle's servo and motor dynamics, as the bridge's physics would run them.
inline auto lauv_actuator_physics() {
  return [dynamics = sim::ActuatorDynamics(lauv_4fin().vehicle)](SerialWorld& w, double dt_s) {
    dynamics.advance(w.setpoints, dt_s, w.actuators);
  };
}

// A line of an annotated capture: "t_rel t_unix D>dev|dev>D n hex... |ascii|".
struct CaptureLine {
  char section;  // 'A', 'B', 'C'
  double t_rel_s;
  bool from_driver;  // D>dev: bytes the unmodified driver wrote
  Bytes bytes;
};

inline std::vector<CaptureLine> load_capture(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file);
  std::vector<CaptureLine> lines;
  char section = '?';
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("# === ", 0) == 0) {
      section = line[6];
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line.substr(0, line.find('|')));
    CaptureLine c{section, 0.0, false, {}};
    double t_unix = 0;
    std::string dir;
    std::size_t n = 0;
    ls >> c.t_rel_s >> t_unix >> dir >> n;
    c.from_driver = dir == "D>dev";
    std::string byte;
    while (ls >> byte) c.bytes.push_back(static_cast<std::uint8_t>(std::stoul(byte, nullptr, 16)));
    if (c.bytes.size() != n) throw std::runtime_error(fmt::format("{}: byte count mismatch in '{}'", file, line));
    lines.push_back(std::move(c));
  }
  return lines;
}

inline std::string capture_path(const std::string& device) { return source_path("tests/serial/data/" + device + ".txt"); }

}  // namespace lauv::test::lucl_test
