// report.html: one self-contained page (inline CSS and SVG; a few lines of JS only add a row
// filter, the page reads the same without it). Every text from the campaign's files is escaped.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <string_view>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "campaign_report_model.h"

namespace lauv::bridge::campaign_report {
namespace {

constexpr std::size_t kWorstPlots = 6;

std::string esc(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += ch;
    }
  }
  return out;
}

template <typename... Args>
void put(std::string& out, fmt::format_string<Args...> f, Args&&... args) {
  fmt::format_to(std::back_inserter(out), f, std::forward<Args>(args)...);
}

// Axis values as labels: an empty value (a job without that axis) must still show.
std::string shown(const std::string& value) { return value.empty() ? "(none)" : value; }

std::string shorten(const std::string& text, std::size_t max_chars) {
  if (text.size() <= max_chars) return text;
  std::size_t cut = max_chars - 1;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
  return text.substr(0, cut) + "\u2026";
}

const char* verdict_label(JobState s) { return s == JobState::kNotRun ? "not run" : state_name(s); }

// Red (0) through amber (0.5) to green (1), mixed in RGB (an HSL sweep turns muddy in the
// middle); strong for bars, light for the grid's cells behind text; grey when nothing ran.
std::string rate_colour(const std::optional<double>& rate, bool strong) {
  if (!rate) return strong ? "#afb8c1" : "#eaeef2";
  struct Rgb {
    double r, g, b;
  };
  static constexpr Rgb kStrong[] = {{207, 34, 46}, {212, 167, 44}, {45, 164, 78}};
  static constexpr Rgb kLight[] = {{255, 206, 203}, {255, 236, 168}, {172, 238, 187}};
  const Rgb* stops = strong ? kStrong : kLight;
  const double f = std::clamp(*rate, 0.0, 1.0) * 2;
  const Rgb& a = stops[f < 1 ? 0 : 1];
  const Rgb& b = stops[f < 1 ? 1 : 2];
  const double u = f < 1 ? f : f - 1;
  return fmt::format("#{:02x}{:02x}{:02x}", static_cast<int>(std::lround(a.r + (b.r - a.r) * u)),
                     static_cast<int>(std::lround(a.g + (b.g - a.g) * u)), static_cast<int>(std::lround(a.b + (b.b - a.b) * u)));
}

const char kStyle[] = R"css(
:root{--fg:#1f2328;--muted:#59636e;--line:#d1d9e0;--bg:#f6f8fa;--pass:#1a7f37;--pass-bg:#dafbe1;
--fail:#cf222e;--fail-bg:#ffebe9;--inv:#9a6700;--inv-bg:#fff8c5;--nr:#6e7781;--nr-bg:#eaeef2}
*{box-sizing:border-box}
body{margin:0;background:var(--bg);color:var(--fg);font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"Helvetica Neue",Arial,sans-serif}
main{max-width:1360px;margin:0 auto;padding:20px 24px 48px}
h1{font-size:24px;margin:0 0 4px}h2{font-size:18px;margin:0 0 12px}
section{background:#fff;border:1px solid var(--line);border-radius:8px;padding:16px 20px;margin:16px 0}
nav{font-size:13px;color:var(--muted);margin:8px 0}nav a{color:#0969da;text-decoration:none;margin-right:14px}
.sub{color:var(--muted);margin:0 0 12px}
.tiles{display:flex;flex-wrap:wrap;gap:12px;margin:12px 0}
.tile{background:#fff;border:1px solid var(--line);border-radius:8px;padding:10px 16px;min-width:120px}
.tile .n{font-size:26px;font-weight:600;font-variant-numeric:tabular-nums}.tile .l{color:var(--muted);font-size:12px;text-transform:uppercase;letter-spacing:.04em}
.tile.pass .n{color:var(--pass)}.tile.fail .n{color:var(--fail)}.tile.invalid .n{color:var(--inv)}.tile.not-run .n{color:var(--nr)}
table{border-collapse:collapse;width:100%;font-size:13px}
th,td{border-bottom:1px solid var(--line);padding:5px 8px;text-align:left;vertical-align:top}
th{background:#f6f8fa;font-weight:600;white-space:nowrap}th small{display:block;font-weight:400;color:var(--muted)}
td.num,th.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
tbody tr:nth-child(even){background:#fbfcfd}
code,.id{font-family:ui-monospace,SFMono-Regular,Menlo,Consolas,monospace;font-size:12px;word-break:break-all}
.badge{display:inline-block;padding:1px 8px;border-radius:10px;font-size:12px;font-weight:600;white-space:nowrap}
.badge.pass{background:var(--pass-bg);color:var(--pass)}.badge.fail{background:var(--fail-bg);color:var(--fail)}
.badge.invalid{background:var(--inv-bg);color:var(--inv)}.badge.not_run{background:var(--nr-bg);color:var(--nr)}
td.c-pass{background:var(--pass-bg);color:#116329}td.c-fail{background:var(--fail-bg);color:#a40e26;font-weight:600}td.c-na{color:var(--nr)}
ul.reasons{margin:0;padding-left:18px}
.charts{display:grid;grid-template-columns:repeat(auto-fill,minmax(560px,1fr));gap:16px}
figure{margin:0}figcaption{font-weight:600;margin-bottom:4px}
svg{display:block;width:100%;height:auto;font-family:inherit}
svg text{font-size:12px;fill:var(--fg)}svg .muted{fill:var(--muted)}svg .track{fill:#f0f3f6}svg .grid{stroke:#e6e9ed}svg .axis{stroke:#8c959f}
svg .ttl{font-weight:600}svg.compact text{font-size:10px}
table.grid{width:auto;border-collapse:separate;border-spacing:3px}table.grid th{border:0}table.grid td{border:0;border-radius:4px;text-align:center;min-width:80px;padding:8px 10px;font-variant-numeric:tabular-nums}
table.grid td small{display:block;color:var(--muted);font-size:11px}table.grid th.row{text-align:right}
.plots{display:grid;grid-template-columns:repeat(auto-fill,minmax(600px,1fr));gap:16px}
.plot-card{border:1px solid var(--line);border-radius:8px;padding:10px 12px}
.plot-card figcaption{font-weight:400}.plot-card .why{color:var(--muted);font-size:12px;margin:2px 0 6px}
.note{color:var(--muted)}
.tools{margin:0 0 10px}.tools input[type=search]{padding:4px 8px;width:280px;border:1px solid var(--line);border-radius:6px}
footer{color:var(--muted);font-size:12px}
)css";

// The filter is an extra: the page shows everything without it.
const char kScript[] = R"js(
(function(){var f=document.getElementById('job-filter'),o=document.getElementById('only-failed');
if(!f||!o)return;document.getElementById('job-tools').hidden=false;
function apply(){var q=f.value.toLowerCase();document.querySelectorAll('#jobs-table tbody tr').forEach(function(r){
var v=r.getAttribute('data-verdict');var bad=v==='fail'||v==='invalid';
r.hidden=(o.checked&&!bad)||(q&&r.textContent.toLowerCase().indexOf(q)<0);});}
f.addEventListener('input',apply);o.addEventListener('change',apply);})();
)js";

void header(std::string& out, const CampaignData& data) {
  const Tally& t = data.totals;
  const auto rate = t.pass_rate();
  put(out, "<header><h1>Campaign <span id=\"campaign-name\">{}</span></h1>\n", esc(data.name));
  put(out, "<p class=\"sub\">{} jobs over {} ({} axes), judged by {} criteria.</p>\n", t.jobs,
      data.axes.empty() ? std::string("no axes") : esc(fmt::format("{}", fmt::join(data.axes, " \u00d7 "))),
      data.axes.size(), data.criteria.size());
  out += "<div class=\"tiles\" id=\"counts\">\n";
  const struct {
    const char *cls, *key, *label;
    std::size_t n;
  } tiles[] = {{"", "jobs", "jobs", t.jobs},
               {"pass", "pass", "pass", t.pass},
               {"fail", "fail", "fail", t.fail},
               {"invalid", "invalid", "invalid", t.invalid},
               {"not-run", "not_run", "not run", t.not_run}};
  for (const auto& tile : tiles)
    put(out, "<div class=\"tile {}\"><div class=\"n\" data-count=\"{}\">{}</div><div class=\"l\">{}</div></div>\n",
        tile.cls, tile.key, tile.n, tile.label);
  put(out, "<div class=\"tile\"><div class=\"n\" id=\"pass-rate\">{}</div><div class=\"l\">pass rate, of {} run</div></div>\n",
      rate ? format_percent(*rate) : "\u2014", t.ran());
  out += "</div>\n";
  // The same counts as one bar: how much of the campaign is which.
  out += "<svg id=\"overview-bar\" viewBox=\"0 0 1000 14\" preserveAspectRatio=\"none\" style=\"height:14px\" role=\"img\" "
         "aria-label=\"share of pass, fail, invalid, not run\">";
  if (t.jobs == 0) {
    out += "<rect x=\"0\" y=\"0\" width=\"1000\" height=\"14\" fill=\"#eaeef2\"/>";
  } else {
    double x = 0;
    const std::pair<std::size_t, const char*> parts[] = {
        {t.pass, "#2da44e"}, {t.fail, "#cf222e"}, {t.invalid, "#d4a72c"}, {t.not_run, "#afb8c1"}};
    for (const auto& [n, colour] : parts) {
      const double w = 1000.0 * static_cast<double>(n) / static_cast<double>(t.jobs);
      if (n > 0) put(out, "<rect x=\"{:.2f}\" y=\"0\" width=\"{:.2f}\" height=\"14\" fill=\"{}\"/>", x, w, colour);
      x += w;
    }
  }
  out += "</svg>\n<nav><a href=\"#failures\">Failures first</a><a href=\"#by-axis\">Pass rate per axis</a>"
         "<a href=\"#grid\">Grid</a><a href=\"#worst\">Worst jobs</a><a href=\"#jobs\">Every job</a>"
         "<a href=\"report.csv\">report.csv</a><a href=\"report.json\">report.json</a></nav></header>\n";
}

void axis_cells(std::string& out, const CampaignData& data, const JobRecord& job) {
  for (std::size_t a = 0; a < data.axes.size(); ++a)
    put(out, "<td data-axis=\"{}\">{}</td>", esc(data.axes[a]), esc(shown(job.axis_values[a])));
}

void axis_heads(std::string& out, const CampaignData& data) {
  for (const auto& axis : data.axes) put(out, "<th>{}</th>", esc(axis));
}

void failures_section(std::string& out, const CampaignData& data, const std::vector<const JobRecord*>& order) {
  const std::size_t n = data.totals.fail + data.totals.invalid;
  put(out, "<section id=\"failures\"><h2>Failures first ({})</h2>\n", n);
  if (n == 0) {
    out += "<p class=\"note\">No job failed or was invalid.</p></section>\n";
    return;
  }
  out += "<table id=\"failures-table\"><thead><tr><th>Job</th>";
  axis_heads(out, data);
  out += "<th>Verdict</th><th>Reasons</th></tr></thead><tbody>\n";
  for (const JobRecord* job : order) {
    if (job->state != JobState::kFail && job->state != JobState::kInvalid) continue;
    put(out, "<tr data-job=\"{}\" data-verdict=\"{}\"><td class=\"id\">{}</td>", esc(job->id), state_name(job->state),
        esc(job->id));
    axis_cells(out, data, *job);
    put(out, "<td data-field=\"verdict\"><span class=\"badge {0}\">{0}</span></td><td><ul class=\"reasons\">",
        state_name(job->state));
    if (job->reasons.empty()) out += "<li class=\"note\">(no reason given)</li>";
    for (const auto& reason : job->reasons) put(out, "<li>{}</li>", esc(reason));
    out += "</ul></td></tr>\n";
  }
  out += "</tbody></table></section>\n";
}

// One horizontal bar per value: its pass rate, with "rate · pass/ran" beside it.
void axis_bar_chart(std::string& out, const AxisSummary& axis) {
  std::size_t longest = 4;
  for (const auto& v : axis.values) longest = std::max(longest, std::min<std::size_t>(shown(v.value).size(), 24));
  // Many values (a hundred seeds): thinner rows, so the chart stays a chart.
  const bool compact = axis.values.size() > 30;
  const double width = 640, row = compact ? 15 : 22, bar_h = compact ? 11 : 14, top = 6;
  const double label_w = std::clamp(7.0 * static_cast<double>(longest) + 14, 40.0, 180.0);
  const double bar_w = width - label_w - 190;  // room for "100.0% · 40/40 · 10 not run"
  const double rows_h = row * static_cast<double>(axis.values.size());
  const double height = top + rows_h + 26;
  put(out, "<figure><figcaption>{}</figcaption><svg data-axis=\"{}\" viewBox=\"0 0 {} {}\" role=\"img\" aria-label=\"pass rate per {}\"{}>",
      esc(axis.name), esc(axis.name), width, height, esc(axis.name), compact ? " class=\"compact\"" : "");
  for (int pct = 0; pct <= 100; pct += 25) {
    const double x = label_w + bar_w * pct / 100.0;
    put(out, "<line class=\"grid\" x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1}\" y2=\"{2}\"/>"
             "<text class=\"muted\" x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">{4}%</text>",
        x, top, top + rows_h + 2, top + rows_h + 16, pct);
  }
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    const auto& v = axis.values[i];
    const auto rate = v.tally.pass_rate();
    const double y = top + row * static_cast<double>(i);
    const std::string label = shown(v.value);
    put(out, "<g data-value=\"{}\" data-pass=\"{}\" data-ran=\"{}\"><title>{}: {} of {} run passed</title>", esc(v.value),
        v.tally.pass, v.tally.ran(), esc(label), v.tally.pass, v.tally.ran());
    const double text_y = y + (row + bar_h) / 2 - 2;
    put(out, "<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>", label_w - 8, text_y, esc(shorten(label, 24)));
    put(out, "<rect class=\"track\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{}\" rx=\"2\"/>", label_w,
        y + (row - bar_h) / 2, bar_w, bar_h);
    if (rate)
      put(out, "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{}\" rx=\"2\" fill=\"{}\"/>", label_w,
          y + (row - bar_h) / 2, bar_w * *rate, bar_h, rate_colour(rate, true));
    std::string text = rate ? fmt::format("{} \u00b7 {}/{}", format_percent(*rate), v.tally.pass, v.tally.ran()) : "not run";
    if (rate && v.tally.not_run > 0) text += fmt::format(" \u00b7 {} not run", v.tally.not_run);
    put(out, "<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text></g>", label_w + bar_w + 8, text_y, esc(text));
  }
  put(out, "<line class=\"axis\" x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1}\" y2=\"{2}\"/></svg></figure>\n", label_w, top,
      top + rows_h);
}

void by_axis_section(std::string& out, const CampaignData& data) {
  out += "<section id=\"by-axis\"><h2>Pass rate per axis value</h2>\n";
  if (data.by_axis.empty()) out += "<p class=\"note\">The campaign has no axes.</p>";
  out += "<div class=\"charts\">\n";
  for (const auto& axis : data.by_axis) axis_bar_chart(out, axis);
  out += "</div></section>\n";
}

std::size_t value_index(const AxisSummary& axis, const std::string& value) {
  for (std::size_t i = 0; i < axis.values.size(); ++i)
    if (axis.values[i].value == value) return i;
  return 0;
}

void grid_section(std::string& out, const CampaignData& data) {
  std::vector<std::size_t> wide;  // axes with more than one value
  for (std::size_t a = 0; a < data.by_axis.size() && wide.size() < 2; ++a)
    if (data.by_axis[a].values.size() > 1) wide.push_back(a);
  if (wide.size() < 2) {
    out += "<section id=\"grid\"><h2>Pass/fail grid</h2><p class=\"note\">Needs two axes with more than one value.</p></section>\n";
    return;
  }
  const AxisSummary& rows = data.by_axis[wide[0]];
  const AxisSummary& cols = data.by_axis[wide[1]];
  std::vector<Tally> cells(rows.values.size() * cols.values.size());
  for (const auto& job : data.jobs)
    cells[value_index(rows, job.axis_values[wide[0]]) * cols.values.size() + value_index(cols, job.axis_values[wide[1]])]
        .add(job.state);
  put(out, "<section id=\"grid\"><h2>Pass/fail grid: {} \u00d7 {}</h2>\n<p class=\"note\">Passed/run per cell, coloured by "
           "the pass fraction (grey: nothing run).</p>\n<table class=\"grid\" id=\"grid-table\"><thead><tr><th>{} \\ {}</th>",
      esc(rows.name), esc(cols.name), esc(rows.name), esc(cols.name));
  for (const auto& c : cols.values) put(out, "<th>{}</th>", esc(shown(c.value)));
  out += "</tr></thead><tbody>\n";
  for (std::size_t r = 0; r < rows.values.size(); ++r) {
    put(out, "<tr><th class=\"row\">{}</th>", esc(shown(rows.values[r].value)));
    for (std::size_t c = 0; c < cols.values.size(); ++c) {
      const Tally& t = cells[r * cols.values.size() + c];
      put(out, "<td data-pass=\"{}\" data-ran=\"{}\" style=\"background:{}\">", t.pass, t.ran(), rate_colour(t.pass_rate(), false));
      if (t.jobs == 0) out += "<span class=\"note\">\u2013</span>";
      else put(out, "{}/{}", t.pass, t.ran());
      if (t.not_run > 0) put(out, "<small>{} not run</small>", t.not_run);
      out += "</td>";
    }
    out += "</tr>\n";
  }
  out += "</tbody></table></section>\n";
}

struct Ticks {
  double lo, hi, step;
  int decimals;
};

// 1, 2 or 5 times a power of ten, about five ticks over [lo, hi], the range widened to them.
Ticks nice_ticks(double lo, double hi) {
  if (!(hi > lo)) {
    lo -= 1;
    hi += 1;
  }
  const double raw = (hi - lo) / 5;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double step = (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return {std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step, step, decimals};
}

std::string tick_label(double v, const Ticks& t) { return format_fixed(std::fabs(v) < t.step * 1e-6 ? 0.0 : v, t.decimals); }

// One signal against time: axes, ticks, labels and the line (a gap where a point is null).
void line_plot(std::string& out, const std::vector<double>& t, const std::vector<double>& y, const char* signal,
               const char* y_label, bool down_is_up, const char* colour) {
  const std::size_t n = std::min(t.size(), y.size());
  double t0 = INFINITY, t1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(y[i])) continue;
    t0 = std::min(t0, t[i]), t1 = std::max(t1, t[i]), y0 = std::min(y0, y[i]), y1 = std::max(y1, y[i]);
  }
  if (!(t1 >= t0)) {
    put(out, "<p class=\"note\">No {} in the trace.</p>", signal);
    return;
  }
  const Ticks tx = nice_ticks(t0, t1), ty = nice_ticks(y0, y1);
  const double w = 600, h = 180, left = 54, right = 14, top = 22, bottom = 36;
  const double pw = w - left - right, ph = h - top - bottom;
  auto px = [&](double v) { return left + pw * (v - tx.lo) / (tx.hi - tx.lo); };
  // Depth grows downwards, as the vehicle goes.
  auto py = [&](double v) {
    const double f = (v - ty.lo) / (ty.hi - ty.lo);
    return top + ph * (down_is_up ? f : 1 - f);
  };
  put(out, "<svg data-signal=\"{}\" viewBox=\"0 0 {} {}\" role=\"img\" aria-label=\"{} against time\">", signal, w, h, signal);
  put(out, "<text class=\"ttl\" x=\"{}\" y=\"14\">{}</text>", left, y_label);
  for (double v = tx.lo; v <= tx.hi + tx.step * 1e-6; v += tx.step)
    put(out, "<line class=\"grid\" x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1}\" y2=\"{2}\"/><text class=\"muted\" x=\"{0:.1f}\" "
             "y=\"{3}\" text-anchor=\"middle\">{4}</text>",
        px(v), top, top + ph, top + ph + 14, tick_label(v, tx));
  for (double v = ty.lo; v <= ty.hi + ty.step * 1e-6; v += ty.step)
    put(out, "<line class=\"grid\" x1=\"{0}\" x2=\"{1}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\"/><text class=\"muted\" x=\"{3}\" "
             "y=\"{4:.1f}\" text-anchor=\"end\">{5}</text>",
        left, left + pw, py(v), left - 6, py(v) + 4, tick_label(v, ty));
  put(out, "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" class=\"axis\" stroke=\"#8c959f\"/>", left, top,
      pw, ph);
  put(out, "<text class=\"muted\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">t (s)</text>", left + pw / 2, h - 4);
  out += "<path fill=\"none\" stroke-width=\"1.6\" stroke-linejoin=\"round\" stroke=\"";
  out += colour;
  out += "\" d=\"";
  bool pen_down = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(y[i])) {
      pen_down = false;
      continue;
    }
    put(out, "{}{:.1f} {:.1f}", pen_down ? " L" : " M", px(t[i]), py(y[i]));
    pen_down = true;
  }
  out += "\"/></svg>\n";
}

// Fail, then invalid, then pass; the most criteria failed first; only jobs with a trace.
std::vector<const JobRecord*> worst_jobs(const CampaignData& data) {
  std::vector<const JobRecord*> ran;
  for (const auto& job : data.jobs)
    if (job.state != JobState::kNotRun && !job.trace.t_s.empty()) ran.push_back(&job);
  auto rank = [](JobState s) { return s == JobState::kFail ? 0 : s == JobState::kInvalid ? 1 : 2; };
  std::stable_sort(ran.begin(), ran.end(), [&](const JobRecord* a, const JobRecord* b) {
    if (rank(a->state) != rank(b->state)) return rank(a->state) < rank(b->state);
    return a->failed_criteria() > b->failed_criteria();
  });
  if (ran.size() > kWorstPlots) ran.resize(kWorstPlots);
  return ran;
}

void worst_section(std::string& out, const CampaignData& data) {
  const auto worst = worst_jobs(data);
  put(out, "<section id=\"worst\"><h2>Worst jobs ({})</h2>\n<p class=\"note\">Up to {} jobs with a trace: failed, then "
           "invalid, then passed. Depth is drawn downwards.</p>\n",
      worst.size(), kWorstPlots);
  if (worst.empty()) out += "<p class=\"note\">No job has left a trace yet.</p>";
  out += "<div class=\"plots\">\n";
  for (const JobRecord* job : worst) {
    put(out, "<figure class=\"plot-card\" data-job=\"{}\" data-verdict=\"{}\"><figcaption><span class=\"badge {}\">{}</span> "
             "<code>{}</code>",
        esc(job->id), state_name(job->state), state_name(job->state), verdict_label(job->state), esc(job->id));
    for (std::size_t a = 0; a < data.axes.size(); ++a)
      put(out, " <span class=\"note\">{}={}</span>", esc(data.axes[a]), esc(shown(job->axis_values[a])));
    out += "</figcaption>";
    if (!job->reasons.empty())
      put(out, "<div class=\"why\">{}{}</div>", esc(shorten(job->reasons.front(), 200)),
          job->reasons.size() > 1 ? fmt::format(" (+{} more)", job->reasons.size() - 1) : "");
    line_plot(out, job->trace.t_s, job->trace.depth_m, "depth_m", "depth (m)", true, "#0969da");
    line_plot(out, job->trace.t_s, job->trace.roll_deg, "roll_deg", "roll (deg)", false, "#8250df");
    out += "</figure>\n";
  }
  out += "</div></section>\n";
}

// A criterion's limit and unit for its column's head: the first job's that has one.
std::string criterion_head(const CampaignData& data, const std::string& name) {
  for (const auto& job : data.jobs)
    if (const CriterionCell* c = job.criterion(name); c != nullptr && !c->limit.empty())
      // "within 5 s" already says its unit.
      return c->unit.empty() || c->limit.ends_with(" " + c->unit) ? c->limit : c->limit + " " + c->unit;
  return {};
}

void criterion_cell(std::string& out, const JobRecord& job, const std::string& name) {
  const CriterionCell* c = job.criterion(name);
  if (c == nullptr) {
    put(out, "<td class=\"num\" data-criterion=\"{}\"></td>", esc(name));
    return;
  }
  const char* cls = !c->applicable ? "c-na" : c->passed ? "c-pass" : "c-fail";
  const std::string text = !c->applicable ? "n/a" : c->measured ? format_measured(*c->measured) : "\u2014";
  put(out, "<td class=\"num {}\" data-criterion=\"{}\" data-passed=\"{}\" title=\"{}\">{}</td>", cls, esc(name),
      c->applicable ? (c->passed ? "true" : "false") : "n/a", esc(c->detail), esc(text));
}

void timing_cell(std::string& out, const char* field, const std::optional<double>& v, double scale, int decimals) {
  put(out, "<td class=\"num\" data-field=\"{}\">{}</td>", field, v ? format_fixed(*v * scale, decimals) : "");
}

void jobs_section(std::string& out, const CampaignData& data, const std::vector<const JobRecord*>& order) {
  put(out, "<section id=\"jobs\"><h2>Every job ({})</h2>\n<p class=\"note\">Failed, invalid, passed, not run; campaign "
           "order within each. Measured values to 4 significant digits; hover a value for how it was measured.</p>\n"
           "<div class=\"tools\" id=\"job-tools\" hidden><input type=\"search\" id=\"job-filter\" placeholder=\"Filter "
           "jobs\u2026\"> <label><input type=\"checkbox\" id=\"only-failed\"> only fail and invalid</label></div>\n",
      data.jobs.size());
  out += "<table id=\"jobs-table\"><thead><tr><th>Job</th>";
  axis_heads(out, data);
  out += "<th>Verdict</th>";
  for (const auto& name : data.criteria) put(out, "<th class=\"num\">{}<small>{}</small></th>", esc(name), esc(criterion_head(data, name)));
  out += "<th class=\"num\">p99 lateness<small>ms</small></th><th class=\"num\">job wall<small>s</small></th>"
         "<th class=\"num\">overhead<small>s</small></th></tr></thead><tbody>\n";
  for (const JobRecord* job : order) {
    put(out, "<tr data-job=\"{}\" data-verdict=\"{}\"><td class=\"id\">{}</td>", esc(job->id), state_name(job->state), esc(job->id));
    axis_cells(out, data, *job);
    put(out, "<td data-field=\"verdict\"><span class=\"badge {}\">{}</span></td>", state_name(job->state), verdict_label(job->state));
    for (const auto& name : data.criteria) criterion_cell(out, *job, name);
    timing_cell(out, "step_lateness_p99_ms", job->timing.step_lateness_p99_s, 1000.0, 3);
    timing_cell(out, "job_wall_s", job->timing.job_wall_s, 1.0, 1);
    timing_cell(out, "overhead_s", job->timing.overhead_s, 1.0, 2);
    out += "</tr>\n";
  }
  out += "</tbody></table></section>\n";
}

}  // namespace

std::string render_html(const CampaignData& data) {
  std::string out;
  out.reserve(4096 + data.jobs.size() * (600 + 120 * data.criteria.size()));
  const std::string title = data.name.empty() ? std::string("Campaign report") : "Campaign " + data.name + " \u2014 report";
  put(out, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" "
           "content=\"width=device-width,initial-scale=1\"><title>{}</title><style>{}</style></head><body><main>\n",
      esc(title), kStyle);
  header(out, data);
  const auto order = failures_first(data);
  failures_section(out, data, order);
  by_axis_section(out, data);
  grid_section(out, data);
  worst_section(out, data);
  jobs_section(out, data, order);
  out += "<footer>Numbers: measured values to 4 significant digits, p99 lateness in ms to 0.001, job wall time in s to "
         "0.1, overhead in s to 0.01, pass rates of the jobs that ran to 0.1 %. report.csv and report.json hold them at "
         "full precision.</footer>\n</main><script>";
  out += kScript;
  out += "</script></body></html>\n";
  return out;
}

}  // namespace lauv::bridge::campaign_report
