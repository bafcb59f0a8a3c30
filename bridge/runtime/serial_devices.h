// Builds the serial twins and their links from the wiring (devices_on: serial).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "config/bridge_config.h"
#include "runtime/serial_port_runtime.h"

namespace lauv::bridge {

std::vector<std::unique_ptr<SerialPortRuntime>> make_serial_ports(const BridgeConfig& config, boost::asio::io_context& io,
                                                                  const std::string& run_folder, shim::EventSink& events);

}  // namespace lauv::bridge
