#include "analysis/timing_file.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "analysis/ms_text.h"

namespace lauv::bridge::analysis {
namespace {

using Json = nlohmann::ordered_json;

double number_at(const Json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) throw TimingFileError(fmt::format("{}: \"{}\" must be a number", where, key));
  return it->get<double>();
}

std::uint64_t count_at(const Json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_unsigned()) {
    throw TimingFileError(fmt::format("{}: \"{}\" must be a non-negative integer", where, key));
  }
  return it->get<std::uint64_t>();
}

TimingMetric parse_metric(const std::string& name, const Json& j, const std::string& where) {
  if (!j.is_object()) throw TimingFileError(fmt::format("{}: must be an object", where));
  TimingMetric m;
  m.name = name;
  m.count = count_at(j, "count", where);
  m.mean_s = number_at(j, "mean_s", where);
  m.p50_s = number_at(j, "p50_s", where);
  m.p99_s = number_at(j, "p99_s", where);
  m.p999_s = number_at(j, "p999_s", where);
  m.max_s = number_at(j, "max_s", where);
  if (const auto it = j.find("buckets"); it != j.end()) {
    if (!it->is_array()) throw TimingFileError(fmt::format("{}: \"buckets\" must be an array", where));
    for (std::size_t i = 0; i < it->size(); ++i) {
      const std::string bucket_where = fmt::format("{}.buckets[{}]", where, i);
      const Json& b = (*it)[i];
      if (!b.is_object()) throw TimingFileError(fmt::format("{}: must be an object", bucket_where));
      TimingBucket bucket;
      bucket.lower_s = number_at(b, "lower_s", bucket_where);
      if (const auto upper = b.find("upper_s"); upper != b.end() && !upper->is_null()) bucket.upper_s = number_at(b, "upper_s", bucket_where);
      bucket.count = count_at(b, "count", bucket_where);
      m.buckets.push_back(bucket);
    }
  }
  return m;
}

}  // namespace

TimingReport parse_timing_document(const std::string& text, const std::string& source_name) {
  Json document;
  try {
    document = Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw TimingFileError(fmt::format("{}: not JSON: {}", source_name, e.what()));
  }
  if (!document.is_object()) throw TimingFileError(fmt::format("{}: expected a JSON object", source_name));
  TimingReport report;
  report.source = source_name;
  const Json* metrics = nullptr;
  if (const auto it = document.find("metrics"); it != document.end()) {
    report.format = "timing.json";
    metrics = &*it;
    if (const auto c = document.find("counters"); c != document.end() && !c->is_null()) report.counters = *c;
  } else if (const auto t = document.find("timing"); t != document.end()) {
    report.format = "summary.json";
    metrics = &*t;
    for (const char* key : {"t_sim_s", "steps", "max_step_lateness_s"}) {
      if (const auto c = document.find(key); c != document.end()) report.counters[key] = *c;
    }
  } else {
    throw TimingFileError(fmt::format("{}: neither a timing.json (\"metrics\") nor a summary.json (\"timing\")", source_name));
  }
  if (!metrics->is_object()) throw TimingFileError(fmt::format("{}: \"{}\" must be an object", source_name, report.format == "timing.json" ? "metrics" : "timing"));
  for (const auto& [name, value] : metrics->items()) {
    report.metrics.push_back(parse_metric(name, value, fmt::format("{}: {}", source_name, name)));
  }
  return report;
}

TimingReport read_timing_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TimingFileError(fmt::format("{}: cannot open", path));
  std::stringstream text;
  text << in.rdbuf();
  return parse_timing_document(text.str(), path);
}

Json timing_report_json(const TimingReport& r) {
  Json metrics = Json::object();
  for (const auto& m : r.metrics) {
    Json buckets = Json::array();
    for (const auto& b : m.buckets) {
      buckets.push_back({{"lower_s", b.lower_s}, {"upper_s", b.upper_s ? Json(*b.upper_s) : Json(nullptr)}, {"count", b.count}});
    }
    metrics[m.name] = {{"count", m.count}, {"mean_s", m.mean_s}, {"p50_s", m.p50_s}, {"p99_s", m.p99_s},
                       {"p999_s", m.p999_s}, {"max_s", m.max_s}, {"buckets", std::move(buckets)}};
  }
  return Json{{"kind", "bridge_timing"},
              {"source", r.source},
              {"format", r.format},
              {"definitions", {{"quantile", "upper edge of the log-linear histogram bucket holding the nearest rank (<= 26 % above the truth, never above max)"}}},
              {"metrics", std::move(metrics)},
              {"counters", r.counters}};
}

std::string timing_report_table(const TimingReport& r) {
  std::string out = fmt::format("{} ({}): bridge timing [ms] (quantiles: histogram bucket upper edge, <= 26 % above the truth)\n",
                                r.source, r.format);
  std::size_t width = 6;
  for (const auto& m : r.metrics) width = std::max(width, m.name.size());
  out += fmt::format("{:<{}}  {:>9}  {:>9}  {:>9}  {:>9}  {:>9}  {:>9}\n", "metric", width, "count", "mean", "p50", "p99", "p99.9", "max");
  for (const auto& m : r.metrics) {
    out += fmt::format("{:<{}}  {:>9}  {:>9}  {:>9}  {:>9}  {:>9}  {:>9}\n", m.name, width, m.count, ms_text(m.mean_s), ms_text(m.p50_s),
                       ms_text(m.p99_s), ms_text(m.p999_s), ms_text(m.max_s));
  }
  if (!r.counters.empty()) {
    out += "counters:";
    for (const auto& [key, value] : r.counters.items())
      if (key != "can_bus_timing") out += fmt::format(" {}={}", key, value.dump());  // (its own view: bus_response_view.h)
    out += "\n";
  }
  return out;
}

}  // namespace lauv::bridge::analysis
