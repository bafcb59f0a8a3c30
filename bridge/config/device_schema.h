// A device twin's config section: its declared parameters (Params::visit) as optional
// schema keys with their defaults, and a serial device's link keys.
#pragma once

#include <string>

#include <fmt/format.h>

#include "config/device_wiring.h"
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

// A serial device's section with its link keys (enabled, link, path, baud, tcp_*); the twin's
// own parameters follow in it.
ParamSchema& serial_wiring_section(ParamSchema& devices, const std::string& key, const std::string& description,
                                   SerialDeviceWiring& wiring);

}  // namespace lauv::bridge
