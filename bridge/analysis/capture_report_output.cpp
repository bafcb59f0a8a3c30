#include "analysis/capture_report_output.h"

#include <algorithm>

#include <fmt/format.h>

#include "analysis/ms_text.h"

namespace lauv::bridge::analysis {
namespace {

using Json = nlohmann::ordered_json;

Json optional_number(const std::optional<double>& value) { return value ? Json(*value) : Json(nullptr); }

std::optional<double> mean_error_percent(const PeriodStatistics& p) {
  if (!p.nominal_s || p.periods == 0) return std::nullopt;
  return (p.mean_s - *p.nominal_s) / *p.nominal_s * 100.0;
}

Json message_json(const MessageReport& m) {
  const PeriodStatistics& p = m.periods;
  const bool judged = p.nominal_s.has_value();
  return Json{{"interface", m.interface},
              {"id", m.id},
              {"id_hex", id_text(m.id, m.extended)},
              {"extended", m.extended},
              {"name", m.name.empty() ? Json(nullptr) : Json(m.name)},
              {"count", p.frames},
              {"periods", p.periods},
              {"nominal_period_s", optional_number(p.nominal_s)},
              {"period_s",
               {{"mean", p.mean_s},
                {"stddev", p.stddev_s},
                {"min", p.min_s},
                {"p50", p.p50_s},
                {"p99", p.p99_s},
                {"p999", p.p999_s},
                {"max", p.max_s}}},
              {"mean_error_percent", optional_number(mean_error_percent(p))},
              {"gaps", judged ? Json(p.gaps) : Json(nullptr)},
              {"missing_frames", judged ? Json(p.missing_frames) : Json(nullptr)},
              {"bursts", judged ? Json(p.bursts) : Json(nullptr)}};
}

}  // namespace

std::string id_text(std::uint32_t id, bool extended) { return extended ? fmt::format("{:08X}", id) : fmt::format("{:03X}", id); }

Json capture_report_json(const CaptureReport& r) {
  Json messages = Json::array();
  for (const auto& m : r.messages) messages.push_back(message_json(m));
  Json loads = Json::array();
  for (const auto& l : r.bus_loads) {
    loads.push_back({{"interface", l.interface},
                     {"frames", l.frames},
                     {"bits", l.bits},
                     {"duration_s", l.duration_s},
                     {"average_percent", l.average_load * 100.0},
                     {"max_1s_percent", l.max_window_load * 100.0},
                     {"max_1s_window_start_s", l.max_window_start_s}});
  }
  Json pairs = Json::array();
  for (const auto& p : r.pairs) {
    pairs.push_back({{"request", p.spec.request.label},
                     {"request_id_hex", id_text(p.spec.request.id, p.spec.request.extended)},
                     {"reply", p.spec.reply.label},
                     {"reply_id_hex", id_text(p.spec.reply.id, p.spec.reply.extended)},
                     {"requests", p.requests},
                     {"answered", p.answered},
                     {"unanswered", p.unanswered},
                     {"unsolicited_replies", p.unsolicited_replies},
                     {"latency_s", {{"mean", p.mean_s}, {"p50", p.p50_s}, {"p99", p.p99_s}, {"max", p.max_s}}}});
  }
  return Json{
      {"kind", "can_capture"},
      {"source", r.source},
      {"dbc", r.dbc_source.empty() ? Json(nullptr) : Json(r.dbc_source)},
      {"bitrate_bit_s", r.bitrate_bit_s},
      {"definitions",
       {{"period", "difference of consecutive timestamps of one message on one interface, after sorting by time"},
        {"stddev", "population standard deviation of the periods"},
        {"quantile", "nearest rank: the k-th smallest period, k = ceil(q * periods)"},
        {"gap", "a period > 1.5 x nominal; missing_frames sums round(period / nominal) - 1"},
        {"burst", "a period < 0.5 x nominal"},
        {"frame_bits", "worst-case stuffing as canbusload: 55 + 10 * data bytes (11-bit ID), 80 + 10 * data bytes (29-bit)"},
        {"bus_load", "bits / (bitrate * capture duration); max over 1-s windows from the first frame"}}},
      {"capture",
       {{"format", r.format},
        {"lines", r.lines},
        {"frames", r.frames},
        {"other_packets", r.other_packets},
        {"bad_lines", r.bad_lines},
        {"bad_line_examples", r.bad_line_examples},
        {"first_s", r.first_s},
        {"last_s", r.last_s},
        {"duration_s", r.duration_s}}},
      {"messages", std::move(messages)},
      {"bus_load", std::move(loads)},
      {"pairs", std::move(pairs)}};
}

std::string capture_report_table(const CaptureReport& r) {
  std::string out = fmt::format("{}: {} frames over {:.3f} s, {} bad {}{}{}\n", r.source, r.frames, r.duration_s, r.bad_lines,
                                r.format == "candump" || r.format.empty() ? "lines" : "packets",
                                r.dbc_source.empty() ? "" : ", DBC ", r.dbc_source);
  if (r.other_packets > 0) out += fmt::format("  {} packets not CAN data frames (error frames, other link types)\n", r.other_packets);
  for (const auto& example : r.bad_line_examples) out += fmt::format("  skipped {}\n", example);

  std::size_t iface_width = 5;
  std::size_t name_width = 4;
  for (const auto& m : r.messages) {
    iface_width = std::max(iface_width, m.interface.size());
    name_width = std::max(name_width, m.name.size());
  }
  out += fmt::format("\nperiods [ms] (quantiles: nearest rank; gap: > 1.5 x nominal, burst: < 0.5 x nominal)\n");
  out += fmt::format("{:<{}}  {:>8}  {:<{}}  {:>7}  {:>8}  {:>8}  {:>7}  {:>7}  {:>8}  {:>8}  {:>8}  {:>8}  {:>8}  {:>5}  {:>7}  {:>6}\n",
                     "iface", iface_width, "id", "name", name_width, "count", "nominal", "mean", "err%", "stddev", "min",
                     "p50", "p99", "p99.9", "max", "gaps", "missing", "bursts");
  for (const auto& m : r.messages) {
    const PeriodStatistics& p = m.periods;
    const auto err = mean_error_percent(p);
    const bool judged = p.nominal_s.has_value();
    const bool has_periods = p.periods > 0;
    auto period = [&](double s) { return has_periods ? ms_text(s) : std::string("-"); };
    out += fmt::format(
        "{:<{}}  {:>8}  {:<{}}  {:>7}  {:>8}  {:>8}  {:>7}  {:>7}  {:>8}  {:>8}  {:>8}  {:>8}  {:>8}  {:>5}  {:>7}  {:>6}\n",
        m.interface, iface_width, id_text(m.id, m.extended), m.name.empty() ? "-" : m.name, name_width, p.frames,
        judged ? ms_text(*p.nominal_s) : "-", period(p.mean_s), err ? fmt::format("{:+.2f}", *err) : "-",
        has_periods ? fmt::format("{:.3f}", p.stddev_s * 1e3) : "-", period(p.min_s), period(p.p50_s), period(p.p99_s),
        period(p.p999_s), period(p.max_s), judged ? fmt::format("{}", p.gaps) : "-",
        judged ? fmt::format("{}", p.missing_frames) : "-", judged ? fmt::format("{}", p.bursts) : "-");
  }

  out += fmt::format("\nbus load at {} bit/s (worst-case stuffing as canbusload: 55/80 + 10 bits per data byte)\n", r.bitrate_bit_s);
  for (const auto& l : r.bus_loads) {
    out += fmt::format("{:<{}}  {} frames  {} bits  average {:.2f} %  max 1-s window {:.2f} % (at +{:.0f} s)\n", l.interface,
                       iface_width, l.frames, l.bits, l.average_load * 100.0, l.max_window_load * 100.0, l.max_window_start_s);
  }

  if (!r.pairs.empty()) {
    out += "\nrequest -> reply latency [ms] (first reply on the same interface before the next request)\n";
    for (const auto& p : r.pairs) {
      out += fmt::format("{} -> {}: {} requests, {} answered, {} unanswered, {} unsolicited replies", p.spec.request.label,
                         p.spec.reply.label, p.requests, p.answered, p.unanswered, p.unsolicited_replies);
      if (p.answered > 0) out += fmt::format("; p50 {}  p99 {}  max {}", ms_text(p.p50_s), ms_text(p.p99_s), ms_text(p.max_s));
      out += "\n";
    }
  }
  return out;
}

}  // namespace lauv::bridge::analysis
