// Errors about one named item of a list in a file (a scenario's fault, a campaign's
// criterion): once the item has a name, every message about it carries it ("fault 'x': ...").
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "config/config_error.h"
#include "config/param_schema.h"

namespace lauv::bridge {

struct NamedConfigErrors {
  std::string file;
  std::string what;  // "fault", "criterion"
  std::string name;  // empty until read

  std::string named(const std::string& message) const { return (name.empty() ? "" : what + " '" + name + "': ") + message; }
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& message) const {
    throw ConfigError(file, line_of(node), key, named(message));
  }
  // Reads with a schema; its errors get the item's name.
  template <typename Read>
  void reading(Read&& read) const {
    try {
      read();
    } catch (const ConfigError& e) {
      if (name.empty()) throw;
      throw ConfigError(e.file(), e.line(), e.key(), named(e.message()));
    }
  }
};

}  // namespace lauv::bridge
