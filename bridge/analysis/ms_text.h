#pragma once
// Durations in the reports' text tables: milliseconds with three decimals (microsecond resolution).

#include <string>

#include <fmt/format.h>

namespace lauv::bridge::analysis {
inline std::string ms_text(double seconds) { return fmt::format("{:.3f}", seconds * 1e3); }
}  // namespace lauv::bridge::analysis
