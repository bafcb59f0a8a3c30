// What a YAML scalar is under the YAML 1.2 core schema — the one rule every file lauv-hil
// reads is held to (configs, worlds, scenarios, `ctl add-fault --file`): null/~; true/false
// (also True, TRUE, False, FALSE); integers [-+]?[0-9]+, 0x[0-9a-fA-F]+, 0o[0-7]+; floats
// [-+]?(.digits|digits[.digits])([eE][-+]?digits), .inf, .nan; anything else is text.
// (YAML 1.1's yes/no/on/off/y/n are text here, as in YAML 1.2.)
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace lauv::bridge {

enum class CoreKind : std::uint8_t { kNull, kBool, kInteger, kFloat, kText };

struct CoreScalar {
  CoreKind kind = CoreKind::kText;
  bool boolean = false;
  // kInteger: the value, in whichever of the two holds it (an integer beyond both is a float).
  std::optional<std::int64_t> signed_value;
  std::optional<std::uint64_t> unsigned_value;
  double number = 0.0;  // kInteger and kFloat: the value as a double (.inf, .nan included)
};

// A plain (unquoted) scalar's type and value.
CoreScalar core_scalar(const std::string& text);

// YAML 1.1's booleans that are text under the core schema: a hint for the error a file gets.
bool is_yaml11_boolean_word(const std::string& text);

}  // namespace lauv::bridge
