// An error in a configuration file, naming the file, the line and the key.
#pragma once

#include <stdexcept>
#include <string>

namespace lauv::bridge {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, int line, const std::string& key, const std::string& message);
  // The same error made by a command-line override: named "--set KEY=VALUE", no file or line.
  static ConfigError in_override(const std::string& key, const std::string& value, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based; 0 when unknown
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }  // what() without "file:line: 'key': "

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string message_;
};

}  // namespace lauv::bridge
