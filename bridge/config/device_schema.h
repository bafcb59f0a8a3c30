// A device twin's config section: its declared parameters (Params::visit) as optional
// schema keys with their defaults, and a serial device's link keys.
#pragma once

#include <fmt/format.h>

#include "config/bridge_config.h"
#include "config/param_schema.h"

namespace lauv::bridge {

// Turns a twin's declared parameters into optional schema keys with their defaults.
class SchemaVisitor {
 public:
  explicit SchemaVisitor(ParamSchema& schema) : schema_(schema) {}
  void number(const char* key, double& value, double min, double max, const char* unit, const char* description) {
    schema_.number(key, &value, min, max, unit, description).defaulted(fmt::format("{}", value));
  }
  void flag(const char* key, bool& value, const char* description) {
    schema_.boolean(key, &value, description).defaulted(value ? "true" : "false");
  }

 private:
  ParamSchema& schema_;
};

// A CAN device's section: the twin's own declared parameters.
template <class Params>
void can_device_section(ParamSchema& devices, const std::string& key, const std::string& description, Params& params) {
  ParamSchema& section = devices.section(key, description, true);
  SchemaVisitor visitor(section);
  params.visit(visitor);
}

// A serial device's link keys (enabled, link, path, baud, tcp_*).
ParamSchema& serial_wiring_section(ParamSchema& devices, const std::string& key, const std::string& description,
                                   SerialDeviceWiring& wiring);

// A serial device's section: its link, then the twin's own declared parameters.
template <class Params>
void serial_device_section(ParamSchema& devices, const std::string& key, const std::string& description,
                           SerialDeviceWiring& wiring, Params& params) {
  ParamSchema& s = serial_wiring_section(devices, key, description, wiring);
  SchemaVisitor visitor(s);
  params.visit(visitor);
}

}  // namespace lauv::bridge
