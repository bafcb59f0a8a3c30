#include "runtime/serial_devices.h"

#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "broom_twin.h"
#include "random.h"
#include "keller_twin.h"
#include "micromodem_twin.h"
#include "microstrain_3dm_gx3_twin.h"
#include "nmea_gps_twin.h"
#include "scrtv4_twin.h"

namespace lauv::bridge {

namespace {
std::unique_ptr<SerialLink> make_link(const SerialWiring& wiring, const SerialDeviceWiring& w, boost::asio::io_context& io,
                                      int baud) {
  if (w.link == "tcp") return make_tcp_server_link(io, w.tcp_address, static_cast<int>(w.tcp_port));
  if (w.link == "serial") return make_serial_port_link(io, w.path, baud);
  const std::filesystem::path p(w.path);
  return make_pty_link(io, p.is_absolute() ? w.path : (std::filesystem::path(wiring.tty_dir) / p).string(), baud);
}
}  // namespace

namespace {

struct TwinMaker {
  const char* name;
  const SerialDeviceWiring& (*wiring)(const BridgeConfig&);
  std::unique_ptr<shim::SerialTwin> (*make)(const BridgeConfig&, shim::EventSink&);
};

const std::vector<TwinMaker>& twin_makers() {
  static const std::vector<TwinMaker> makers = {
      {"broom", [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.broom; },
       [](const BridgeConfig& c, shim::EventSink& ev) -> std::unique_ptr<shim::SerialTwin> {
         return std::make_unique<shim::BroomTwin>(c.serial.broom_params, &ev);
       }},
      {"scrtv4", [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.scrtv4; },
       [](const BridgeConfig& c, shim::EventSink& ev) -> std::unique_ptr<shim::SerialTwin> {
         return std::make_unique<shim::Scrtv4Twin>(c.serial.scrtv4_params, sim::derive_seed(c.simulation.seed, "scrtv4"), &ev);
       }},
      {"keller", [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.keller; },
       [](const BridgeConfig& c, shim::EventSink& ev) -> std::unique_ptr<shim::SerialTwin> {
         return std::make_unique<shim::KellerTwin>(c.serial.keller_params, c.simulation.sensors.depth, c.simulation.environment,
                                                   sim::derive_seed(c.simulation.seed, "keller"), &ev);
       }},
      {"ahrs", [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.ahrs; },
       [](const BridgeConfig& c, shim::EventSink& ev) -> std::unique_ptr<shim::SerialTwin> {
         return std::make_unique<shim::Microstrain3dmGx3Twin>(c.serial.ahrs_params, c.simulation.sensors.ahrs,
                                                              c.simulation.environment,
                                                              sim::derive_seed(c.simulation.seed, "gx3"), &ev);
       }},
      {"umodem", [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.umodem; },
       [](const BridgeConfig& c, shim::EventSink& ev) -> std::unique_ptr<shim::SerialTwin> {
         return std::make_unique<shim::MicroModemTwin>(c.serial.umodem_params, sim::derive_seed(c.simulation.seed, "umodem"), &ev);
       }},
      {"gps", [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.gps; },
       [](const BridgeConfig& c, shim::EventSink& ev) -> std::unique_ptr<shim::SerialTwin> {
         return std::make_unique<shim::NmeaGpsTwin>(c.serial.gps_params, c.simulation.sensors.gps, c.simulation.environment,
                                                    sim::derive_seed(c.simulation.seed, "gps-serial"), &ev);
       }},
  };
  return makers;
}

}  // namespace

const std::vector<std::string>& serial_twin_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> list;
    for (const auto& m : twin_makers()) list.emplace_back(m.name);
    return list;
  }();
  return names;
}

std::unique_ptr<shim::SerialTwin> make_serial_twin(const std::string& name, const BridgeConfig& config, shim::EventSink& events) {
  for (const auto& m : twin_makers())
    if (name == m.name) return m.make(config, events);
  throw std::invalid_argument(fmt::format("no serial twin '{}'", name));
}

std::vector<std::unique_ptr<SerialPortRuntime>> make_serial_ports(const BridgeConfig& config, boost::asio::io_context& io,
                                                                  const std::string& run_folder, RuntimeContext& context) {
  std::vector<std::unique_ptr<SerialPortRuntime>> ports;
  for (const auto& m : twin_makers()) {
    const SerialDeviceWiring& wiring = m.wiring(config);
    if (!wiring.enabled) continue;
    auto twin = m.make(config, context.events);
    const int baud = wiring.baud > 0 ? static_cast<int>(wiring.baud) : twin->default_baud();
    auto link = make_link(config.serial, wiring, io, baud);
    ports.push_back(std::make_unique<SerialPortRuntime>(std::move(twin), std::move(link), baud,
                                                        fmt::format("{}/serial-{}.log", run_folder, m.name), context,
                                                        fmt::format("{}/serial-{}.decoded.log", run_folder, m.name)));
  }
  if (ports.empty() && config.devices_on == "serial")
    throw std::runtime_error("devices_on: serial, but every serial twin is disabled");
  return ports;
}

}  // namespace lauv::bridge
