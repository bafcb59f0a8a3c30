// The capture report as one JSON document (--json) and as an aligned terminal table.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "analysis/capture_analysis.h"

namespace lauv::bridge::analysis {

// {"kind": "can_capture", "source", "dbc", "bitrate_bit_s", "definitions", "capture",
//  "messages": [...], "bus_load": [...], "pairs": [...]}; times in seconds, loads in percent.
nlohmann::ordered_json capture_report_json(const CaptureReport& report);

// Periods in milliseconds, loads in percent.
std::string capture_report_table(const CaptureReport& report);

// "020" / "1ABCDEF0", as candump writes IDs.
std::string id_text(std::uint32_t id, bool extended);

}  // namespace lauv::bridge::analysis
