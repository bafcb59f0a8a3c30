#include "analysis/period_plots.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "analysis/capture_report_output.h"
#include "config/data_paths.h"

extern char** environ;

namespace lauv::bridge::analysis {
namespace {

constexpr int kHistogramBins = 50;

std::string file_stem(const MessageReport& m) {
  std::string stem = m.interface + "_" + id_text(m.id, m.extended);
  if (!m.name.empty()) stem += "_" + m.name;
  for (char& c : stem) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
    if (!safe) c = '_';
  }
  return stem;
}

// A gnuplot single-quoted string ('' is a quote inside one).
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw PlotError(fmt::format("cannot write {}", path.string()));
}

std::string histogram_data(const std::vector<std::int64_t>& periods, double& bin_width_ms) {
  const auto [lo, hi] = std::minmax_element(periods.begin(), periods.end());
  const double min_ms = static_cast<double>(*lo) * 1e-6;
  const double span_ms = static_cast<double>(*hi - *lo) * 1e-6;
  bin_width_ms = span_ms > 0.0 ? span_ms / kHistogramBins : 0.001;
  std::vector<std::uint64_t> counts(kHistogramBins, 0);
  for (const std::int64_t p : periods) {
    const double offset_ms = static_cast<double>(p - *lo) * 1e-6;
    const auto bin = std::min<std::size_t>(kHistogramBins - 1, static_cast<std::size_t>(offset_ms / bin_width_ms));
    ++counts[bin];
  }
  std::string out = "# period_ms(bin centre) count\n";
  for (std::size_t b = 0; b < counts.size(); ++b) {
    out += fmt::format("{:.6f} {}\n", min_ms + (static_cast<double>(b) + 0.5) * bin_width_ms, counts[b]);
  }
  return out;
}

int run_gnuplot(const std::string& gnuplot, const std::string& script) {
  const char* argv[] = {gnuplot.c_str(), script.c_str(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, gnuplot.c_str(), nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  std::string_view dirs = path ? path : "/usr/bin:/bin";
  while (!dirs.empty()) {
    const std::size_t colon = dirs.find(':');
    const std::string dir(dirs.substr(0, colon));
    dirs = colon == std::string_view::npos ? std::string_view{} : dirs.substr(colon + 1);
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/gnuplot";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

std::vector<std::string> write_period_plots(const CaptureReport& report, const std::string& folder) {
  const std::string gnuplot = find_gnuplot();
  if (gnuplot.empty()) {
    throw PlotError(fmt::format("--png needs gnuplot, which is not on PATH (Debian: {})", install_hint("gnuplot-nox")));
  }
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw PlotError(fmt::format("cannot create {}: {}", folder, ec.message()));
  const std::filesystem::path dir = std::filesystem::absolute(folder);

  const std::int64_t t0_ns = static_cast<std::int64_t>(report.first_s * 1e9);
  std::string script = "set terminal pngcairo noenhanced size 900,500 font 'DejaVu Sans,10'\nset grid\nunset key\nset offsets 0, 0, graph 0.05, 0\n";
  std::vector<std::string> pngs;
  for (const MessageReport& m : report.messages) {
    if (m.times_ns.size() < 2) continue;
    const std::string stem = file_stem(m);
    const std::string title = fmt::format("{} {} {}", m.interface, id_text(m.id, m.extended), m.name);
    std::string series = "# time_s(from the capture's first frame) period_ms\n";
    std::vector<std::int64_t> periods;
    periods.reserve(m.times_ns.size() - 1);
    for (std::size_t i = 1; i < m.times_ns.size(); ++i) {
      const std::int64_t period = m.times_ns[i] - m.times_ns[i - 1];
      periods.push_back(period);
      series += fmt::format("{:.6f} {:.6f}\n", static_cast<double>(m.times_ns[i] - t0_ns) * 1e-9, static_cast<double>(period) * 1e-6);
    }
    double bin_width_ms = 0.0;
    write_text(dir / (stem + "_periods.dat"), series);
    write_text(dir / (stem + "_histogram.dat"), histogram_data(periods, bin_width_ms));
    const std::string nominal =
        m.periods.nominal_s ? fmt::format("set arrow 1 from graph 0, first {0} to graph 1, first {0} nohead dt 2 lc rgb 'red'\n",
                                          *m.periods.nominal_s * 1e3)
                            : std::string("unset arrow 1\n");
    const std::string histogram_png = (dir / (stem + "_histogram.png")).string();
    const std::string period_png = (dir / (stem + "_period.png")).string();
    script += fmt::format(
        "unset arrow 1\nset output {}\nset title {}\nset xlabel 'period [ms]'\nset ylabel 'frames'\nset boxwidth {}\n"
        "set style fill solid 0.6\nplot {} using 1:2 with boxes lc rgb '#2060a0'\n",
        quoted(histogram_png), quoted(title + " period histogram"), bin_width_ms, quoted((dir / (stem + "_histogram.dat")).string()));
    script += fmt::format("set output {}\nset title {}\nset xlabel 'time [s]'\nset ylabel 'period [ms]'\n{}"
                          "plot {} using 1:2 with points pt 7 ps 0.3 lc rgb '#2060a0'\n",
                          quoted(period_png), quoted(title + " period over time (red: DBC cycle time)"), nominal,
                          quoted((dir / (stem + "_periods.dat")).string()));
    pngs.push_back(histogram_png);
    pngs.push_back(period_png);
  }
  script += "set output\n";
  const std::string script_path = (dir / "plots.gp").string();
  write_text(script_path, script);
  if (pngs.empty()) return pngs;
  const int status = run_gnuplot(gnuplot, script_path);
  if (status != 0) throw PlotError(fmt::format("gnuplot {} failed (exit status {})", script_path, status));
  return pngs;
}

}  // namespace lauv::bridge::analysis
