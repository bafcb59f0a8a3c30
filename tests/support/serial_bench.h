// A serial twin on the bench, with nothing but bytes and virtual time: a world with a hand-set
// truth, a sink recording every write with its time (and the twin's events), the bridge's
// stepping on its 10 ms grid, and the annotated captures (tests/serial/data/<device>.txt, copies
// of the protocol specs' captures) read back. The one harness of the serial twin tests.
#pragma once

#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "device_world.h"
#include "serial_twin.h"
#include "test_paths.h"
#include "held_serial_output.h"
#include "vehicle_fixture.h"

namespace lauv::test {

using Bytes = std::vector<std::uint8_t>;

// "2A 01 00 AB" (spaces optional) -> bytes; throws on a non-hex digit or an odd count.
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

// Bytes -> "2A 01 00 AB" (assertion messages).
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

// One write of the twin: its bytes, the same as text (the NMEA twins), and when they leave.
struct Written {
  double t_s;
  Bytes bytes;
  std::string text;
};

// The bridge's port in small: what the twin decides is held until its step comes (a power
// cycle can still lose it), then recorded as written, its decoded line to `decoded_sink`.
class RecordingSink : public shim::TwinOutput, public HeldSerialOutput, public shim::EventSink {
 public:
  // What is due before t_end_s goes out (the end of the step just advanced).
  void release_before(double t_end_s) {
    HeldSerialOutput::release_before(t_end_s, [this](double t_send_s, const shim::SerialBlock& block) {
      if (decoded_sink != nullptr && !block.decoded.empty()) decoded_sink->decoded(t_send_s, false, block.decoded);
      writes.push_back({t_send_s, block.bytes, std::string(block.bytes.begin(), block.bytes.end())});
    });
  }
  void measured(double, const std::string& device, const char* quantity, double value) override {
    measurements[device + "/" + quantity] = value;
  }
  void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) override {
    events.push_back(fmt::format("{:.3f} {} {} {}", t_s, device, kind, detail));
  }
  // Every byte written, in order.
  Bytes all() const { return bytes_since(0); }
  // The bytes of the writes from writes[mark] on.
  Bytes bytes_since(std::size_t mark) const {
    Bytes out;
    for (std::size_t i = mark; i < writes.size(); ++i) out.insert(out.end(), writes[i].bytes.begin(), writes[i].bytes.end());
    return out;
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
  // Writes leaving in [t_from, t_to).
  std::vector<Written> between(double t_from, double t_to) const {
    std::vector<Written> out;
    for (const auto& w : writes)
      if (w.t_s >= t_from && w.t_s < t_to) out.push_back(w);
    return out;
  }
  bool has_event(const std::string& kind) const { return count_events(kind) > 0; }
  std::size_t count_events(const std::string& kind) const {
    std::size_t n = 0;
    for (const auto& e : events)
      if (e.find(" " + kind + " ") != std::string::npos) ++n;
    return n;
  }
  void clear() { writes.clear(); }
  // The twin's set-point changes land here (the bench's world), as the bridge applies them.
  void set_setpoints(const shim::SetpointChange& change, double) override {
    if (setpoints != nullptr) shim::apply(change, *setpoints);
  }

  std::vector<Written> writes;
  std::vector<std::string> events;
  std::map<std::string, double> measurements;  // "device/quantity": the latest reading the twin reported
  sim::ActuatorSetpoints* setpoints = nullptr;
  shim::DecodedSink* decoded_sink = nullptr;
};

// The world a twin sees: the vehicle at rest at position_ned_m, four fins centred.
struct SerialWorld {
  explicit SerialWorld(const sim::Vector3& position_ned_m = sim::Vector3::Zero(),
                       const sim::EnvironmentParams& environment_params = lauv_4fin().environment)
      : environment(environment_params) {
    truth.position_ned_m = position_ned_m;
    actuators.fin_angles_rad.assign(4, 0.0);
    setpoints.fin_angles_rad.assign(4, 0.0);
  }
  void set_attitude(double phi_rad, double theta_rad, double psi_rad) {
    truth.euler = {phi_rad, theta_rad, psi_rad};
    truth.body_to_earth = sim::rotation_from_euler(truth.euler);
  }
  // Water at exactly `degC` at every depth.
  void set_water_temperature(double degC) {
    environment.surface_temperature_degC = degC;
    environment.temperature_gradient_degC_per_m = 0.0;
  }
  shim::DeviceWorld view() { return {truth, actuators, setpoints, environment, acoustic_peers}; }

  sim::VehicleState truth;
  sim::ActuatorState actuators;
  sim::ActuatorSetpoints setpoints;
  sim::EnvironmentParams environment;
  std::vector<shim::AcousticPeer> acoustic_peers;  // the other vehicles' modems (a multi-vehicle world)
};

// Bytes from the driver, taken in at t_s (in one piece, or one byte per call).
inline void send(shim::SerialTwin& twin, SerialWorld& world, const Bytes& bytes, double t_s) {
  shim::DeviceWorld w = world.view();
  twin.receive(bytes.data(), bytes.size(), t_s, w);
}
inline void send(shim::SerialTwin& twin, SerialWorld& world, const std::string& text, double t_s) {
  send(twin, world, Bytes(text.begin(), text.end()), t_s);
}
inline void send_bytewise(shim::SerialTwin& twin, SerialWorld& world, const Bytes& bytes, double t_s) {
  shim::DeviceWorld w = world.view();
  for (std::uint8_t b : bytes) twin.receive(&b, 1, t_s, w);
}
inline void send_bytewise(shim::SerialTwin& twin, SerialWorld& world, const std::string& text, double t_s) {
  send_bytewise(twin, world, Bytes(text.begin(), text.end()), t_s);
}

// The bridge's loop: the steps of dt_s from t_from_s (t_from_s + k dt_s, never accumulated)
// that start before t_to_s, each advancing the twin through [t, t + dt).
inline long steps_between(double t_from_s, double t_to_s, double dt_s) {
  return std::max(0L, static_cast<long>(std::ceil((t_to_s - t_from_s) / dt_s - 1e-6)));
}
// The twin's set-point changes go to the world's set-points through the sink.
inline void connect(shim::SerialTwin& twin, SerialWorld& world, RecordingSink& sink) {
  sink.setpoints = &world.setpoints;
  twin.set_setpoint_output(&sink);
  twin.set_output(&sink);
}
// One step as the bridge runs it: the twin's timers if one falls in it, then what is due in it.
inline void step(shim::SerialTwin& twin, SerialWorld& world, RecordingSink& sink, double t_s, double dt_s) {
  connect(twin, world, sink);
  world.truth.time_s = t_s;
  shim::DeviceWorld w = world.view();
  if (twin.next_deadline_s() < t_s + dt_s) twin.advance(t_s, dt_s, w);
  sink.release_before(t_s + dt_s);
}
// The same with the world given: the twin's timers (unconditionally), then what is due in the step.
inline void advance(shim::SerialTwin& twin, RecordingSink& sink, double t_s, double dt_s, const shim::DeviceWorld& w) {
  twin.set_output(&sink);
  twin.advance(t_s, dt_s, w);
  sink.release_before(t_s + dt_s);
}
inline void run(shim::SerialTwin& twin, SerialWorld& world, RecordingSink& sink, double t_from_s, double t_to_s,
                double dt_s = 0.01) {
  const long n = steps_between(t_from_s, t_to_s, dt_s);
  for (long k = 0; k < n; ++k) step(twin, world, sink, t_from_s + static_cast<double>(k) * dt_s, dt_s);
}

// Writes `request` at t_s (in one piece) and returns what the twin sends within window_s.
inline std::vector<Written> exchange_writes(shim::SerialTwin& twin, SerialWorld& world, RecordingSink& sink,
                                            const Bytes& request, double t_s, double window_s = 0.05) {
  sink.clear();
  connect(twin, world, sink);
  send(twin, world, request, t_s);
  run(twin, world, sink, t_s, t_s + window_s);
  return sink.writes;
}
inline Bytes exchange(shim::SerialTwin& twin, SerialWorld& world, RecordingSink& sink, const Bytes& request, double t_s,
                      double window_s = 0.05) {
  exchange_writes(twin, world, sink, request, t_s, window_s);
  return sink.all();
}

// The same loop with the clock kept by the bench: steps from t0_s, the world and the sink its own.
class Bench {
 public:
  explicit Bench(shim::SerialTwin& twin, SerialWorld initial_world = SerialWorld(), double t0_s = 1.0, double dt_s = 0.01)
      : world(std::move(initial_world)), twin_(twin), t0_s_(t0_s), dt_s_(dt_s) {
    connect(twin_, world, sink);
  }
  double now() const { return t0_s_ + static_cast<double>(steps_) * dt_s_; }
  double dt() const { return dt_s_; }
  void send(const Bytes& bytes) {
    connect(twin_, world, sink);
    test::send(twin_, world, bytes, now());
  }
  void send_each_byte(const Bytes& bytes) {
    connect(twin_, world, sink);
    send_bytewise(twin_, world, bytes, now());
  }
  void step() {
    test::step(twin_, world, sink, now(), dt_s_);
    ++steps_;
  }
  void run(double seconds) {
    const long n = steps_between(now(), now() + seconds, dt_s_);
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
    const long n = steps_between(now(), now() + seconds, dt_s_);
    for (long k = 0; k < n; ++k) {
      physics(world, dt_s_);
      step();
    }
  }

  SerialWorld world;
  RecordingSink sink;

 private:
  shim::SerialTwin& twin_;
  double t0_s_;
  double dt_s_;
  long steps_ = 0;
};

// A line of an annotated capture: "t_rel t_unix D>dev|dev>D n hex... |ascii|".
struct CaptureLine {
  char section = '?';  // 'A', 'B', 'C', 'D'
  double t_rel_s = 0.0;
  bool from_driver = false;  // D>dev: bytes the unmodified driver wrote
  Bytes bytes;
  std::string text;  // the same bytes as text (the NMEA captures)
};

// tests/serial/data/<device>.txt; throws when it is missing or a line's byte count is wrong.
inline std::vector<CaptureLine> load_capture(const std::string& device) {
  const std::string file = source_path("tests/serial/data/" + device + ".txt");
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
    std::istringstream fields(line.substr(0, line.find('|')));
    CaptureLine c;
    c.section = section;
    double t_unix = 0;
    std::string dir;
    std::size_t n = 0;
    fields >> c.t_rel_s >> t_unix >> dir >> n;
    c.from_driver = dir == "D>dev";
    for (std::string byte; fields >> byte;) c.bytes.push_back(static_cast<std::uint8_t>(std::stoul(byte, nullptr, 16)));
    if (c.bytes.size() != n) throw std::runtime_error(fmt::format("{}: byte count mismatch in '{}'", file, line));
    c.text.assign(c.bytes.begin(), c.bytes.end());
    lines.push_back(std::move(c));
  }
  return lines;
}

}  // namespace lauv::test
