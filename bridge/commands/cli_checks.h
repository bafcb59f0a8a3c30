// Checks of the subcommands' numeric options. CLI11's Range lets NaN through (every
// comparison with it is false) and its unsigned conversion turns "-1" into 2^64-1, so each
// number is read here and must be finite and in range: a bad value exits 2 with its option.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "config/simulation_config.h"

namespace lauv::bridge {

// A finite number in [min, max] (unit for the message).
CLI::Validator finite_in(double min, double max, const std::string& unit);
// A finite number in (min, max]: a duration of 0 would mean "no run" or "for ever".
CLI::Validator finite_above(double min, double max, const std::string& unit);
// Digits only, within 64 bits (no sign, no exponent).
CLI::Validator whole_number_64();

// A path to create a file at: not empty, not a folder (exit 2). Whether it can be written is
// found when it is opened (a runtime error, exit 1, naming the file and the reason).
CLI::Validator file_to_write();

// --set KEY=VALUE list; a malformed one is a CLI::ValidationError (exit 2).
std::vector<ConfigOverride> parse_overrides(const std::vector<std::string>& texts);

}  // namespace lauv::bridge
