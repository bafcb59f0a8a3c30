#include "runtime/serial_devices.h"

#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "devices/device_registry.h"

namespace lauv::bridge {

namespace {
std::unique_ptr<SerialLink> make_link(const SerialWiring& wiring, const SerialDeviceWiring& w, boost::asio::io_context& io,
                                      int baud) {
  if (w.link == SerialLinkKind::kTcp) {
    TcpServerOptions options;
    options.bind_address = w.tcp_address;
    options.port = w.tcp_port;
    options.clients = w.tcp_clients == TcpClients::kReplace ? TcpClientPolicy::kReplace : TcpClientPolicy::kRefuse;
    options.allow_remote = w.tcp_allow_remote;
    return make_tcp_server_link(io, std::move(options));
  }
  if (w.link == SerialLinkKind::kSerial) return make_serial_port_link(io, w.path, baud);
  const std::filesystem::path p(w.path);
  return make_pty_link(io, p.is_absolute() ? w.path : (std::filesystem::path(wiring.tty_dir) / p).string(), baud);
}

const DeviceEntry& serial_entry(const std::string& key) {
  for (const auto& e : device_registry())
    if (e.bus == DeviceBus::kSerial && e.key == key) return e;
  throw std::invalid_argument(fmt::format("no serial twin '{}'", key));
}
}  // namespace

const std::vector<std::string>& serial_twin_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> list;
    for (const auto& e : device_registry())
      if (e.bus == DeviceBus::kSerial) list.push_back(e.key);
    return list;
  }();
  return names;
}

std::unique_ptr<shim::SerialTwin> make_serial_twin(const std::string& name, const BridgeConfig& config, shim::EventSink& events) {
  const DeviceEntry& e = serial_entry(name);
  return e.make_serial(config, e.seed_for(config.simulation.seed), &events);
}

std::vector<std::unique_ptr<SerialPortRuntime>> make_serial_ports(const BridgeConfig& config, boost::asio::io_context& io,
                                                                  const std::string& run_folder, RuntimeContext& context) {
  std::vector<std::unique_ptr<SerialPortRuntime>> ports;
  for (const DeviceEntry* e : wired_devices(config)) {
    if (e->bus != DeviceBus::kSerial) continue;
    const SerialDeviceWiring& wiring = e->serial_wiring(config);
    auto twin = e->make_serial(config, e->seed_for(config.simulation.seed), &context.events);
    const int baud = wiring.baud > 0 ? wiring.baud : e->default_baud;
    auto link = make_link(config.serial, wiring, io, baud);
    ports.push_back(std::make_unique<SerialPortRuntime>(e->device, std::move(twin), std::move(link), baud,
                                                        fmt::format("{}/serial-{}.log", run_folder, e->key), context,
                                                        fmt::format("{}/serial-{}.decoded.log", run_folder, e->key)));
  }
  if (ports.empty() && config.devices_on == DevicesOn::kSerial)
    throw std::runtime_error("devices_on: serial, but every serial twin is disabled");
  return ports;
}

}  // namespace lauv::bridge
