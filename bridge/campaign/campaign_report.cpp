#include "campaign_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "campaign_report_model.h"

namespace lauv::bridge {
namespace campaign_report {

const char* state_name(JobState state) {
  switch (state) {
    case JobState::kPass: return "pass";
    case JobState::kFail: return "fail";
    case JobState::kInvalid: return "invalid";
    case JobState::kNotRun: return "not_run";
  }
  return "not_run";
}

const CriterionCell* JobRecord::criterion(const std::string& wanted) const {
  for (const auto& c : criteria)
    if (c.name == wanted) return &c;
  return nullptr;
}

std::size_t JobRecord::failed_criteria() const {
  return static_cast<std::size_t>(
      std::count_if(criteria.begin(), criteria.end(), [](const CriterionCell& c) { return c.applicable && !c.passed; }));
}

void Tally::add(JobState state) {
  ++jobs;
  switch (state) {
    case JobState::kPass: ++pass; break;
    case JobState::kFail: ++fail; break;
    case JobState::kInvalid: ++invalid; break;
    case JobState::kNotRun: ++not_run; break;
  }
}

std::optional<double> Tally::pass_rate() const {
  if (ran() == 0) return std::nullopt;
  return static_cast<double>(pass) / static_cast<double>(ran());
}

std::vector<const JobRecord*> failures_first(const CampaignData& data) {
  auto rank = [](JobState s) {
    switch (s) {
      case JobState::kFail: return 0;
      case JobState::kInvalid: return 1;
      case JobState::kPass: return 2;
      case JobState::kNotRun: return 3;
    }
    return 3;
  };
  std::vector<const JobRecord*> out;
  out.reserve(data.jobs.size());
  for (const auto& job : data.jobs) out.push_back(&job);
  std::stable_sort(out.begin(), out.end(),
                   [&](const JobRecord* a, const JobRecord* b) { return rank(a->state) < rank(b->state); });
  return out;
}

std::string format_measured(double value) {
  if (!std::isfinite(value)) return fmt::format("{}", value);
  // %.4g turns 12345 into 1.235e+04; whole numbers read better there.
  if (std::fabs(value) >= 1e4 && std::fabs(value) < 1e15) return fmt::format("{:.0f}", value);
  return fmt::format("{:.4g}", value);
}

std::string format_fixed(double value, int decimals) { return fmt::format("{:.{}f}", value, decimals); }

std::string format_percent(double fraction) { return fmt::format("{:.1f}%", 100.0 * fraction); }

namespace {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

[[noreturn]] void fail_file(const std::string& file, const std::string& what) {
  throw std::runtime_error(fmt::format("campaign report: {}: {}", file, what));
}

std::string read_whole(const std::string& file) {
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (f == nullptr) fail_file(file, "cannot be read");
  std::string text;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) text.append(buffer, n);
  std::fclose(f);
  return text;
}

Json load_json(const std::string& file) {
  if (!std::filesystem::is_regular_file(file)) fail_file(file, "missing (or not a file)");
  try {
    Json j = Json::parse(read_whole(file));
    if (!j.is_object()) fail_file(file, "not a JSON object");
    return j;
  } catch (const Json::parse_error& e) {
    fail_file(file, fmt::format("not JSON: {}", e.what()));
  }
}

// Accessors that name the file and the key when a value has the wrong type.
const Json* optional_member(const Json& obj, const char* key) {
  const auto it = obj.find(key);
  return it == obj.end() || it->is_null() ? nullptr : &*it;
}

std::string string_of(const Json& v, const std::string& file, const std::string& key) {
  if (!v.is_string()) fail_file(file, fmt::format("\"{}\" is not a string", key));
  return v.get<std::string>();
}

// An axis value is text, but a hand-written file may say `seed: 3`.
std::string value_text(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

std::optional<double> number_of(const Json* v, const std::string& file, const std::string& key) {
  if (v == nullptr) return std::nullopt;
  if (!v->is_number()) fail_file(file, fmt::format("\"{}\" is not a number", key));
  return v->get<double>();
}

bool bool_of(const Json& obj, const char* key, bool fallback, const std::string& file) {
  const Json* v = optional_member(obj, key);
  if (v == nullptr) return fallback;
  if (!v->is_boolean()) fail_file(file, fmt::format("\"{}\" is not true or false", key));
  return v->get<bool>();
}

std::vector<std::string> string_list(const Json& obj, const char* key, const std::string& file) {
  std::vector<std::string> out;
  const Json* v = optional_member(obj, key);
  if (v == nullptr) return out;
  if (!v->is_array()) fail_file(file, fmt::format("\"{}\" is not a list", key));
  for (const auto& item : *v) out.push_back(string_of(item, file, key));
  return out;
}

// A job id names its folder: nothing that climbs out of jobs/.
bool safe_job_id(const std::string& id) {
  return !id.empty() && id != "." && id != ".." && id.find('/') == std::string::npos &&
         id.find('\0') == std::string::npos;
}

std::vector<double> trace_series(const Json& trace, const char* key, const std::string& file) {
  std::vector<double> out;
  const Json* v = optional_member(trace, key);
  if (v == nullptr) return out;
  if (!v->is_array()) fail_file(file, fmt::format("\"trace.{}\" is not a list", key));
  out.reserve(v->size());
  for (const auto& x : *v) {
    if (x.is_null()) out.push_back(std::nan(""));
    else if (x.is_number()) out.push_back(x.get<double>());
    else fail_file(file, fmt::format("\"trace.{}\" holds something that is not a number", key));
  }
  return out;
}

CriterionCell read_criterion(const Json& c, const std::string& file) {
  if (!c.is_object()) fail_file(file, "a \"criteria\" entry is not an object");
  CriterionCell cell;
  const Json* name = optional_member(c, "name");
  if (name == nullptr) fail_file(file, "a criterion has no \"name\"");
  cell.name = string_of(*name, file, "criteria.name");
  cell.applicable = bool_of(c, "applicable", true, file);
  cell.passed = bool_of(c, "passed", false, file);
  cell.measured = number_of(optional_member(c, "measured"), file, "criteria.measured");
  if (const Json* u = optional_member(c, "unit")) cell.unit = string_of(*u, file, "criteria.unit");
  if (const Json* l = optional_member(c, "limit")) cell.limit = string_of(*l, file, "criteria.limit");
  if (const Json* d = optional_member(c, "detail")) cell.detail = string_of(*d, file, "criteria.detail");
  return cell;
}

void read_verdict(JobRecord& job, const std::string& file) {
  const Json v = load_json(file);
  const Json* verdict = optional_member(v, "verdict");
  if (verdict == nullptr) fail_file(file, "no \"verdict\"");
  const std::string kind = string_of(*verdict, file, "verdict");
  if (kind == "pass") job.state = JobState::kPass;
  else if (kind == "fail") job.state = JobState::kFail;
  else if (kind == "invalid") job.state = JobState::kInvalid;
  else fail_file(file, fmt::format("\"verdict\" is \"{}\", not pass, fail or invalid", kind));
  job.reasons = string_list(v, "reasons", file);
  if (const Json* list = optional_member(v, "criteria")) {
    if (!list->is_array()) fail_file(file, "\"criteria\" is not a list");
    for (const auto& c : *list) job.criteria.push_back(read_criterion(c, file));
  }
  if (const Json* t = optional_member(v, "timing")) {
    if (!t->is_object()) fail_file(file, "\"timing\" is not an object");
    job.timing.step_lateness_p99_s = number_of(optional_member(*t, "step_lateness_p99_s"), file, "timing.step_lateness_p99_s");
    job.timing.job_wall_s = number_of(optional_member(*t, "job_wall_s"), file, "timing.job_wall_s");
    job.timing.overhead_s = number_of(optional_member(*t, "overhead_s"), file, "timing.overhead_s");
  }
  if (const Json* t = optional_member(v, "trace")) {
    if (!t->is_object()) fail_file(file, "\"trace\" is not an object");
    job.trace.t_s = trace_series(*t, "t_s", file);
    job.trace.depth_m = trace_series(*t, "depth_m", file);
    job.trace.roll_deg = trace_series(*t, "roll_deg", file);
  }
}

JobRecord read_campaign_job(const Json& j, std::size_t index, const std::vector<std::string>& axes,
                            const std::string& file) {
  if (!j.is_object()) fail_file(file, fmt::format("jobs[{}] is not an object", index));
  JobRecord job;
  job.index = index;
  const Json* id = optional_member(j, "id");
  if (id == nullptr) fail_file(file, fmt::format("jobs[{}] has no \"id\"", index));
  job.id = id->is_number_integer() ? id->dump() : string_of(*id, file, "jobs.id");
  if (!safe_job_id(job.id)) fail_file(file, fmt::format("jobs[{}]: \"{}\" cannot name a job folder", index, job.id));
  const Json* job_axes = optional_member(j, "axes");
  if (job_axes != nullptr && !job_axes->is_object()) fail_file(file, fmt::format("jobs[{}].axes is not an object", index));
  for (const auto& axis : axes) {
    const Json* value = job_axes != nullptr ? optional_member(*job_axes, axis.c_str()) : nullptr;
    job.axis_values.push_back(value != nullptr ? value_text(*value) : std::string());
  }
  return job;
}

void tally(CampaignData& data) {
  data.by_axis.clear();
  for (const auto& axis : data.axes) data.by_axis.push_back({axis, {}});
  for (const auto& job : data.jobs) {
    data.totals.add(job.state);
    for (std::size_t a = 0; a < data.axes.size(); ++a) {
      auto& values = data.by_axis[a].values;
      auto it = std::find_if(values.begin(), values.end(),
                             [&](const AxisValueTally& v) { return v.value == job.axis_values[a]; });
      if (it == values.end()) it = values.insert(values.end(), {job.axis_values[a], {}});
      it->tally.add(job.state);
    }
  }
}

CampaignData read_campaign(const std::string& dir) {
  const std::string file = (std::filesystem::path(dir) / "campaign.json").string();
  const Json c = load_json(file);
  CampaignData data;
  if (const Json* name = optional_member(c, "name")) data.name = string_of(*name, file, "name");
  data.axes = string_list(c, "axes", file);
  data.criteria = string_list(c, "criteria", file);
  const Json* jobs = optional_member(c, "jobs");
  if (jobs == nullptr || !jobs->is_array()) fail_file(file, "\"jobs\" is missing or not a list");
  data.jobs.reserve(jobs->size());
  for (std::size_t i = 0; i < jobs->size(); ++i) {
    JobRecord job = read_campaign_job((*jobs)[i], i, data.axes, file);
    const std::string verdict = (std::filesystem::path(dir) / "jobs" / job.id / "verdict.json").string();
    // No verdict.json: the job has not run (yet); anything else there must read.
    if (std::filesystem::exists(verdict)) read_verdict(job, verdict);
    data.jobs.push_back(std::move(job));
  }
  tally(data);
  return data;
}

OrderedJson optional_number(const std::optional<double>& v) { return v ? OrderedJson(*v) : OrderedJson(nullptr); }

OrderedJson tally_json(const Tally& t) {
  return {{"jobs", t.jobs}, {"pass", t.pass}, {"fail", t.fail}, {"invalid", t.invalid}, {"not_run", t.not_run}};
}

OrderedJson job_json(const CampaignData& data, const JobRecord& job) {
  OrderedJson axes = OrderedJson::object();
  for (std::size_t a = 0; a < data.axes.size(); ++a) axes[data.axes[a]] = job.axis_values[a];
  OrderedJson criteria = OrderedJson::object();
  for (const auto& c : job.criteria)
    criteria[c.name] = {{"passed", c.passed}, {"applicable", c.applicable}, {"measured", optional_number(c.measured)},
                        {"limit", c.limit}, {"unit", c.unit}};
  return {{"id", job.id},
          {"axes", std::move(axes)},
          {"verdict", state_name(job.state)},
          {"reasons", job.reasons},
          {"criteria", std::move(criteria)},
          {"timing",
           {{"step_lateness_p99_s", optional_number(job.timing.step_lateness_p99_s)},
            {"job_wall_s", optional_number(job.timing.job_wall_s)},
            {"overhead_s", optional_number(job.timing.overhead_s)}}}};
}

std::string report_json(const CampaignData& data) {
  OrderedJson by_axis = OrderedJson::object();
  for (const auto& axis : data.by_axis) {
    OrderedJson values = OrderedJson::object();
    for (const auto& v : axis.values) values[v.value] = tally_json(v.tally);
    by_axis[axis.name] = std::move(values);
  }
  OrderedJson jobs = OrderedJson::array();
  for (const auto& job : data.jobs) jobs.push_back(job_json(data, job));
  const OrderedJson report = {{"campaign", data.name},
                              {"counts", tally_json(data.totals)},
                              {"pass_rate", optional_number(data.totals.pass_rate())},
                              {"axes", data.axes},
                              {"pass_rate_by_axis", std::move(by_axis)},
                              {"jobs", std::move(jobs)}};
  // Text from user files may not be UTF-8: replaced, never a throw halfway through the report.
  return report.dump(2, ' ', false, OrderedJson::error_handler_t::replace) + "\n";
}

// RFC 4180: a field with a comma, quote, CR or LF is quoted, its quotes doubled; CRLF rows.
void csv_field(std::string& out, const std::string& field) {
  if (field.find_first_of(",\"\r\n") == std::string::npos) {
    out += field;
    return;
  }
  out += '"';
  for (char ch : field) {
    if (ch == '"') out += '"';
    out += ch;
  }
  out += '"';
}

void csv_row(std::string& out, const std::vector<std::string>& fields) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) out += ',';
    csv_field(out, fields[i]);
  }
  out += "\r\n";
}

// Full precision (the shortest text that reads back as the same double); empty when none.
std::string csv_number(const std::optional<double>& v) { return v ? fmt::format("{}", *v) : std::string(); }

std::string report_csv(const CampaignData& data) {
  std::vector<std::string> header{"id"};
  header.insert(header.end(), data.axes.begin(), data.axes.end());
  header.push_back("verdict");
  for (const auto& name : data.criteria) {
    header.push_back(name);
    header.push_back(name + " passed");
  }
  for (const char* t : {"step_lateness_p99_s", "job_wall_s", "overhead_s", "reasons"}) header.push_back(t);
  std::string out;
  csv_row(out, header);
  for (const auto& job : data.jobs) {
    std::vector<std::string> row{job.id};
    row.insert(row.end(), job.axis_values.begin(), job.axis_values.end());
    row.push_back(state_name(job.state));
    for (const auto& name : data.criteria) {
      const CriterionCell* c = job.criterion(name);
      row.push_back(c != nullptr ? csv_number(c->measured) : std::string());
      // "n/a": the criterion did not apply to this job; empty: the job has no such result.
      row.push_back(c == nullptr ? "" : !c->applicable ? "n/a" : c->passed ? "true" : "false");
    }
    row.push_back(csv_number(job.timing.step_lateness_p99_s));
    row.push_back(csv_number(job.timing.job_wall_s));
    row.push_back(csv_number(job.timing.overhead_s));
    std::string reasons;
    for (const auto& r : job.reasons) reasons += (reasons.empty() ? "" : "; ") + r;
    row.push_back(std::move(reasons));
    csv_row(out, row);
  }
  return out;
}

// Written beside and renamed over: a browser reloading the page never sees half a file.
void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) fail_file(tmp.string(), "cannot be written");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail_file(path.string(), fmt::format("cannot be written: {}", ec.message()));
}

}  // namespace
}  // namespace campaign_report

CampaignReportSummary write_campaign_report(const std::string& campaign_dir) {
  namespace cr = campaign_report;
  const cr::CampaignData data = cr::read_campaign(campaign_dir);
  const std::filesystem::path dir(campaign_dir);
  cr::write_atomically(dir / "report.json", cr::report_json(data));
  cr::write_atomically(dir / "report.csv", cr::report_csv(data));
  cr::write_atomically(dir / "report.html", cr::render_html(data));
  return {data.totals.jobs, data.totals.pass, data.totals.fail, data.totals.invalid, data.totals.not_run};
}

}  // namespace lauv::bridge
