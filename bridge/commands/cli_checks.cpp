#include "commands/cli_checks.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

namespace lauv::bridge {
namespace {

// The whole text as a double (strtod: also "nan", "inf", hex floats, which then fail the checks).
bool read_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

std::string with_unit(const std::string& unit) { return unit.empty() ? "" : " " + unit; }

}  // namespace

CLI::Validator finite_in(double min, double max, const std::string& unit) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0.0;
        if (!read_number(text, v)) return fmt::format("'{}' is not a number", text);
        if (!std::isfinite(v) || !(v >= min && v <= max))
          return fmt::format("{} is not a finite number in [{:g}, {:g}]{}", text, min, max, with_unit(unit));
        return {};
      },
      fmt::format("in [{:g}, {:g}]{}", min, max, with_unit(unit)));
}

CLI::Validator finite_above(double min, double max, const std::string& unit) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0.0;
        if (!read_number(text, v)) return fmt::format("'{}' is not a number", text);
        if (!std::isfinite(v) || !(v > min && v <= max))
          return fmt::format("{} is not a finite number in ({:g}, {:g}]{}", text, min, max, with_unit(unit));
        return {};
      },
      fmt::format("in ({:g}, {:g}]{}", min, max, with_unit(unit)));
}

CLI::Validator whole_number_64() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (text.empty() || error != std::errc() || end != text.data() + text.size())
          return fmt::format("'{}' is not a whole number in [0, 18446744073709551615]", text);
        return {};
      },
      "0..2^64-1");
}

CLI::Validator file_to_write() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.empty()) return "an empty path: give a file name";
        std::error_code ec;
        if (text.back() == '/' || std::filesystem::is_directory(text, ec)) return fmt::format("'{}' is a folder, not a file", text);
        return {};
      },
      "FILE");
}

std::vector<ConfigOverride> parse_overrides(const std::vector<std::string>& texts) {
  std::vector<ConfigOverride> out;
  for (const auto& t : texts) {
    try {
      out.push_back(parse_override(t));
    } catch (const std::invalid_argument& e) {
      throw CLI::ValidationError("--set", e.what());
    }
  }
  return out;
}

}  // namespace lauv::bridge
