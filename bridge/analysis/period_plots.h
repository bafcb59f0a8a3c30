// PNG plots of a capture report with gnuplot: per message a period histogram and the period
// over time. The data files and the gnuplot script stay in the folder beside the PNGs so the
// plots can be restyled and re-run by hand (`gnuplot plots.gp` in that folder).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/capture_analysis.h"

namespace lauv::bridge::analysis {

class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The gnuplot executable on PATH, or empty.
std::string find_gnuplot();

// Writes DIR/<iface>_<id>[_<name>]_{histogram,period}.png for every message with at least two
// frames and returns their paths. Throws PlotError when gnuplot is missing or fails.
std::vector<std::string> write_period_plots(const CaptureReport& report, const std::string& folder);

}  // namespace lauv::bridge::analysis
