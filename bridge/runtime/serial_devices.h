// Builds the serial twins and their links from the wiring (devices_on: serial).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "config/bridge_config.h"
#include "runtime/serial_port_runtime.h"

namespace lauv::bridge {

// The six serial twins by name (broom, scrtv4, keller, ahrs, umodem, gps), in wiring order;
// make_serial_twin throws std::invalid_argument for another name. (Also the fuzz targets'.)
const std::vector<std::string>& serial_twin_names();
std::unique_ptr<shim::SerialTwin> make_serial_twin(const std::string& name, const BridgeConfig& config, shim::EventSink& events);

std::vector<std::unique_ptr<SerialPortRuntime>> make_serial_ports(const BridgeConfig& config, boost::asio::io_context& io,
                                                                  const std::string& run_folder, RuntimeContext& context);

}  // namespace lauv::bridge
