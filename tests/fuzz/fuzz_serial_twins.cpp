// libFuzzer: a driver's bytes into each serial twin (receive, advance, reset, error replies),
// reported through the bridge's real sinks: events.jsonl (RunLogs, where one non-UTF-8 byte
// used to kill the daemon), the decoded log and the hex traffic log, on /dev/shm.
//   byte 0: which twin (serial_twin_names()), byte 1: chunk size, byte 2: flags
//   (bit 0: answer with error replies, bit 1: power cycle half way, bit 2: reopen the port).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "config/bridge_config.h"
#include "logging/run_logs.h"
#include "logging/serial_traffic_log.h"
#include "runtime/serial_devices.h"
#include "held_serial_output.h"
#include "vehicle_simulation.h"

namespace {

using namespace lauv;

// The port's outbox in small: held until due, then counted; a power cycle loses what is held.
class DiscardingByteSink : public test::HeldSerialOutput {
 public:
  void release_before(double t_end_s) {
    HeldSerialOutput::release_before(t_end_s, [this](double t_s, const shim::SerialBlock& block) {
      if (decoded != nullptr && !block.decoded.empty()) decoded->decoded(t_s, false, block.decoded);
      bytes += block.bytes.size();
    });
  }
  std::size_t bytes = 0;
  shim::DecodedSink* decoded = nullptr;
};

struct World {
  bridge::BridgeConfig config = bridge::load_bridge_config(LAUV_SOURCE_DIR "/config/lauv-serial.yaml");
  sim::VehicleSimulation simulation{config.simulation.vehicle, config.simulation.environment, config.simulation.step_s};
  sim::ActuatorSetpoints setpoints;
  std::string folder = "/dev/shm/lauv-fuzz-serial-" + std::to_string(::getpid());
  std::unique_ptr<bridge::RunLogs> logs;
  std::unique_ptr<bridge::SerialDecodedLog> decoded;
  std::unique_ptr<bridge::SerialTrafficLog> traffic;
  long runs = 0;

  World() {
    simulation.reset(config.simulation.initial);
    std::filesystem::create_directories(folder);
  }
  // New (truncated) files now and then: a long run must not fill /dev/shm.
  void fresh_logs_now_and_then() {
    if (runs++ % 4096 != 0) return;
    decoded.reset();
    traffic.reset();
    logs = std::make_unique<bridge::RunLogs>(folder);
    decoded = std::make_unique<bridge::SerialDecodedLog>(folder + "/serial.decoded.log");
    traffic = std::make_unique<bridge::SerialTrafficLog>(folder + "/serial.log");
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static World world;
  if (size < 3) return 0;
  world.fresh_logs_now_and_then();
  const auto& names = bridge::serial_twin_names();
  auto twin = bridge::make_serial_twin(names[data[0] % names.size()], world.config, *world.logs);
  twin->set_decoded_sink(world.decoded.get());
  const std::size_t chunk = 1 + data[1] % 64;
  const std::uint8_t flags = data[2];
  if (flags & 1) twin->set_error_reply(-1);
  shim::DeviceWorld w{world.simulation.state(), world.simulation.actuators(), world.setpoints, world.config.simulation.environment};
  DiscardingByteSink out;
  out.decoded = world.decoded.get();
  twin->set_output(&out);
  const double dt = world.config.simulation.step_s;
  double t = 0.0;
  const auto advance = [&] {
    twin->advance(t, dt, w);
    out.release_before(t + dt);
  };
  advance();
  const std::size_t half = 3 + (size - 3) / 2;
  for (std::size_t pos = 3; pos < size; pos += chunk) {
    const std::size_t n = std::min(chunk, size - pos);
    world.traffic->record(t, 0.0, true, data + pos, n);
    twin->receive(data + pos, n, t, w);
    if (pos <= half && half < pos + n) {
      if (flags & 2) twin->reset(t);
      if (flags & 4) twin->on_port_reopened(t);
    }
    t += dt;
    advance();
  }
  // Long enough for every reply and periodic output queued by the requests.
  for (int i = 0; i < 50; ++i, t += dt) advance();
  world.logs->flush();
  world.decoded->flush();
  world.traffic->flush();
  return 0;
}
