#include "yaml_core_schema.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <string_view>

namespace lauv::bridge {
namespace {

template <typename Integer>
std::optional<Integer> parse_integer(std::string_view digits, int base) {
  Integer value{};
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value, base);
  if (error != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
  return value;
}

CoreScalar integer(std::optional<std::int64_t> s, std::optional<std::uint64_t> u) {
  CoreScalar c;
  c.kind = CoreKind::kInteger;
  c.signed_value = s;
  c.unsigned_value = u;
  if (s && *s >= 0) c.unsigned_value = static_cast<std::uint64_t>(*s);
  if (u && *u <= static_cast<std::uint64_t>(INT64_MAX)) c.signed_value = static_cast<std::int64_t>(*u);
  c.number = s ? static_cast<double>(*s) : static_cast<double>(*u);
  return c;
}

}  // namespace

CoreScalar core_scalar(const std::string& text) {
  static const std::regex decimal("[-+]?[0-9]+"), hex("0x[0-9a-fA-F]+"), octal("0o[0-7]+");
  static const std::regex real("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  static const std::regex infinity("[-+]?\\.(inf|Inf|INF)"), not_a_number("\\.(nan|NaN|NAN)");
  CoreScalar c;
  if (text.empty() || text == "~" || text == "null" || text == "Null" || text == "NULL") {
    c.kind = CoreKind::kNull;
    return c;
  }
  if (text == "true" || text == "True" || text == "TRUE" || text == "false" || text == "False" || text == "FALSE") {
    c.kind = CoreKind::kBool;
    c.boolean = text[0] == 't' || text[0] == 'T';
    return c;
  }
  const std::string_view view = text;
  if (std::regex_match(text, hex)) {
    if (auto u = parse_integer<std::uint64_t>(view.substr(2), 16)) return integer(std::nullopt, u);
  } else if (std::regex_match(text, octal)) {
    if (auto u = parse_integer<std::uint64_t>(view.substr(2), 8)) return integer(std::nullopt, u);
  } else if (std::regex_match(text, decimal)) {
    const std::string_view digits = view.front() == '+' ? view.substr(1) : view;
    if (auto s = parse_integer<std::int64_t>(digits, 10)) return integer(s, std::nullopt);
    if (auto u = parse_integer<std::uint64_t>(digits, 10)) return integer(std::nullopt, u);
    // Too big for 64 bits: a float, as a reader with doubles sees it.
  }
  if (std::regex_match(text, decimal) || std::regex_match(text, real)) {
    c.kind = CoreKind::kFloat;
    c.number = std::strtod(text.c_str(), nullptr);
    return c;
  }
  if (std::regex_match(text, infinity)) {
    c.kind = CoreKind::kFloat;
    c.number = text[0] == '-' ? -HUGE_VAL : HUGE_VAL;
    return c;
  }
  if (std::regex_match(text, not_a_number)) {
    c.kind = CoreKind::kFloat;
    c.number = std::nan("");
    return c;
  }
  return c;  // text
}

bool is_yaml11_boolean_word(const std::string& text) {
  static const std::regex words("y|Y|yes|Yes|YES|n|N|no|No|NO|on|On|ON|off|Off|OFF");
  return std::regex_match(text, words);
}

}  // namespace lauv::bridge
