#include "verdict.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <set>
#include <string_view>

#include <sys/stat.h>

#include <fmt/format.h>

#include "config/config_error.h"
#include "config/named_config_errors.h"
#include "config/param_schema.h"
#include "config/yaml_core_schema.h"

namespace lauv::bridge {

// A named namespace, not an anonymous one: this file is compiled in a unity batch with its
// neighbours, whose helpers could have the same names.
namespace verdict_impl {

constexpr double kHuge = 1e300;
// How far before a window's end the run may stop and still count as covering it (a few truth rows).
constexpr double kWindowEndSlack_s = 0.05;
// Times compared as read from a log written with a few decimals.
constexpr double kTimeEpsilon_s = 1e-9;

// ---------------------------------------------------------------------------------------------
// Text

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// A number as the campaign file gave it (limits, targets): the shortest text that reads back.
std::string number_text(double v) { return fmt::format("{}", v); }

// A measured value: whole numbers as such, others to four significant digits.
std::string measured_text(double v) {
  if (std::fabs(v) < 1e15 && v == std::floor(v)) return fmt::format("{:.0f}", v);
  if (std::fabs(v) >= 1000.0) return fmt::format("{:.1f}", v);
  return fmt::format("{:.4g}", v);
}

// A time in s, to the millisecond, without trailing zeros ("30", "30.25").
std::string time_text(double t_s) {
  std::string s = fmt::format("{:.3f}", t_s);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string with_unit(const std::string& value, const std::string& unit) { return unit.empty() ? value : value + " " + unit; }

// The unit a truth.csv column is in, from its name's suffix.
std::string unit_of(const std::string& signal) {
  if (ends_with(signal, "_m_s")) return "m/s";
  if (ends_with(signal, "_rad_s")) return "rad/s";
  if (ends_with(signal, "_m")) return "m";
  if (ends_with(signal, "_deg")) return "deg";
  if (ends_with(signal, "_rad")) return "rad";
  if (ends_with(signal, "_N")) return "N";
  if (ends_with(signal, "_s")) return "s";
  if (signal == "rpm") return "rpm";
  return "";
}

// A heading's error is the shortest way round: 359 vs 1 deg is 2 deg.
bool wraps_at_360(const std::string& signal) { return signal.find("heading") != std::string::npos && ends_with(signal, "_deg"); }

// ---------------------------------------------------------------------------------------------
// Parsing the campaign file's criteria

struct KindKey {
  const char* key;
  CriterionKind kind;
  const char* example;
};
constexpr KindKey kKinds[] = {
    {"program_exit", CriterionKind::kProgramExit, "program_exit: 0"},
    {"max_abs_error", CriterionKind::kMaxAbsError, "max_abs_error: {signal: depth_m, target: 2.0, window_s: [40, 60], below: 0.5}"},
    {"max_abs", CriterionKind::kMaxAbs, "max_abs: {signal: roll_deg, below: 25}"},
    {"summary", CriterionKind::kSummary, "summary: {key: bad_frames, max: 0}"},
    {"event", CriterionKind::kEvent, "event: {event: fault_on, after_fault: port-fin-jam, within_s: 5}"},
    {"timing", CriterionKind::kTiming, "timing: {step_lateness_p99_below_s: 0.005}"},
};

std::string kind_list() {
  std::string list;
  for (const auto& k : kKinds) list += (list.empty() ? "" : ", ") + std::string(k.key);
  return list;
}


// A number under the one value rule (yaml_core_schema.h), for the elements of window_s.
double core_number(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n.IsScalar()) throw ConfigError(file, line_of(n), key, "expected a number");
  const CoreScalar c = core_scalar(n.Scalar());
  if (c.kind != CoreKind::kInteger && c.kind != CoreKind::kFloat)
    throw ConfigError(file, line_of(n), key, fmt::format("expected a number, got '{}'", n.Scalar()));
  if (!std::isfinite(c.number)) throw ConfigError(file, line_of(n), key, fmt::format("expected a finite number, got '{}'", n.Scalar()));
  return c.number;
}

// window_s: [start, end] in s, 0 <= start < end. Throws unnamed errors (reading() names them).
void read_window(const YAML::Node& v, const std::string& file, const std::string& key, Criterion& out) {
  if (!v.IsSequence() || v.size() != 2) throw ConfigError(file, line_of(v), key, "expected [start, end] in s, e.g. [40, 60]");
  const double start = core_number(v[0], file, key + "[0]");
  const double end = core_number(v[1], file, key + "[1]");
  if (start < 0.0) throw ConfigError(file, line_of(v), key, fmt::format("the window starts at {} s, before 0 s", number_text(start)));
  if (!(start < end))
    throw ConfigError(file, line_of(v), key,
                      fmt::format("the window's start ({} s) must be before its end ({} s)", number_text(start), number_text(end)));
  out.window_start_s = start;
  out.window_end_s = end;
}

// The kind's value must be a mapping: say what one looks like.
void expect_mapping(const NamedConfigErrors& c, const YAML::Node& v, const KindKey& kind) {
  if (!v.IsMap()) c.fail(v, kind.key, fmt::format("expected a mapping, e.g. {}", kind.example));
}

void require(const NamedConfigErrors& c, const YAML::Node& v, const std::string& kind, const char* key, const char* what) {
  if (!v[key]) c.fail(v, kind + "." + key, fmt::format("{} needs {} ({})", kind, key, what));
}

std::function<std::string()> more_than_zero(const char* key, const double* value) {
  return [key, value]() -> std::string { return *value > 0.0 ? "" : fmt::format("{} must be more than 0", key); };
}

// max_abs_error and max_abs: a truth.csv column, a bound, an optional window.
void read_signal_bound(const NamedConfigErrors& c, const YAML::Node& v, const KindKey& kind, Criterion& out) {
  expect_mapping(c, v, kind);
  const bool with_target = kind.kind == CriterionKind::kMaxAbsError;
  const std::string& file = c.file;
  ParamSchema s(ParamRules::kScenario);
  s.text("signal", &out.signal, "a truth.csv column, e.g. depth_m");
  if (with_target) s.number("target", &out.target, -kHuge, kHuge, "", "the value the signal should hold");
  s.custom("window_s", "[start, end] in s (optional: the whole run)",
           [&](const YAML::Node& w, const std::string&, const std::string& key) { read_window(w, file, key, out); })
      .number("below", &out.below, 0.0, kHuge, "", "the bound, in the signal's unit")
      .check(more_than_zero("below", &out.below));
  c.reading([&] { s.check_keys(v, file, kind.key); });
  require(c, v, kind.key, "signal", "a truth.csv column, e.g. depth_m");
  if (with_target) require(c, v, kind.key, "target", "the value the signal should hold");
  require(c, v, kind.key, "below", "the bound on the error, in the signal's unit");
  c.reading([&] { s.apply(v, file, kind.key); });
  if (out.signal.empty()) c.fail(v["signal"], std::string(kind.key) + ".signal", "the signal must not be empty");
}

void read_summary(const NamedConfigErrors& c, const YAML::Node& v, const KindKey& kind, Criterion& out) {
  expect_mapping(c, v, kind);
  ParamSchema s(ParamRules::kScenario);
  s.text("key", &out.key, "a dotted path in summary.json, e.g. bus.tx_dropped")
      .number("max", &out.max, -kHuge, kHuge, "", "the value must be at most this")
      .number("min", &out.min, -kHuge, kHuge, "", "the value must be at least this")
      .number("equals", &out.equals, -kHuge, kHuge, "", "the value must be exactly this");
  c.reading([&] { s.check_keys(v, c.file, kind.key); });
  require(c, v, kind.key, "key", "a dotted path in summary.json, e.g. bus.tx_dropped");
  if (!v["max"] && !v["min"] && !v["equals"]) c.fail(v, "summary", "summary needs max, min or equals");
  if (v["equals"] && (v["max"] || v["min"])) c.fail(v["equals"], "summary.equals", "equals goes alone, not with max or min");
  c.reading([&] { s.apply(v, c.file, kind.key); });
  if (out.key.empty() || out.key.front() == '.' || out.key.back() == '.' || out.key.find("..") != std::string::npos)
    c.fail(v["key"], "summary.key", fmt::format("'{}' is not a dotted path like timing.step_lateness.p99_s", out.key));
  if (out.max && out.min && *out.min > *out.max)
    c.fail(v["min"], "summary.min", fmt::format("min ({}) is more than max ({})", number_text(*out.min), number_text(*out.max)));
}

void read_event(const NamedConfigErrors& c, const YAML::Node& v, const KindKey& kind, Criterion& out) {
  expect_mapping(c, v, kind);
  ParamSchema s(ParamRules::kScenario);
  s.text("event", &out.event, "the event's name in events.jsonl")
      .text("after_fault", &out.after_fault, "a fault's name: the time counts from its start (optional: from the run's start)")
      .number("within_s", &out.within_s, 0.0, kHuge, "s", "how long after it may come")
      .text("device", &out.device, "the device that reports it (optional)")
      .text("detail_contains", &out.detail_contains, "text its detail must contain (optional)");
  c.reading([&] { s.check_keys(v, c.file, kind.key); });
  require(c, v, kind.key, "event", "the event's name in events.jsonl");
  require(c, v, kind.key, "within_s", "how long after the fault's start it may come, in s");
  c.reading([&] { s.apply(v, c.file, kind.key); });
  if (out.event.empty()) c.fail(v["event"], "event.event", "the event must not be empty");
}

void read_timing(const NamedConfigErrors& c, const YAML::Node& v, const KindKey& kind, Criterion& out) {
  expect_mapping(c, v, kind);
  ParamSchema s(ParamRules::kScenario);
  s.number("step_lateness_p99_below_s", &out.step_lateness_p99_below_s, 0.0, kHuge, "s", "the bridge's step lateness budget")
      .check(more_than_zero("step_lateness_p99_below_s", &out.step_lateness_p99_below_s));
  c.reading([&] { s.check_keys(v, c.file, kind.key); });
  require(c, v, kind.key, "step_lateness_p99_below_s", "the 99th percentile of the bridge's step lateness must stay below it, in s");
  c.reading([&] { s.apply(v, c.file, kind.key); });
}

Criterion parse_criterion(const YAML::Node& n, const std::string& file) {
  NamedConfigErrors c{file, "criterion", ""};
  if (!n.IsMap()) c.fail(n, "", fmt::format("a criterion is a mapping: a name and one kind ({})", kind_list()));
  Criterion out;
  out.line = line_of(n);
  ParamSchema s(ParamRules::kScenario);
  s.text("name", &out.name, "unique within the list").integer("program_exit", &out.exit_status, -255, 255, "the program's exit status");
  for (const auto& k : kKinds)
    if (k.kind != CriterionKind::kProgramExit) s.custom(k.key, k.example, [](const YAML::Node&, const std::string&, const std::string&) {});
  s.check_keys(n, file, "");
  if (!n["name"]) c.fail(n, "name", "every criterion needs a name");
  s.apply_key(n, "name", file, "");
  if (out.name.empty()) c.fail(n["name"], "name", "the name must not be empty");
  c.name = out.name;

  std::vector<const KindKey*> given;
  for (const auto& k : kKinds)
    if (n[k.key]) given.push_back(&k);
  if (given.empty()) c.fail(n, "", fmt::format("needs one kind: {}", kind_list()));
  if (given.size() > 1)
    c.fail(n[given[1]->key], given[1]->key, fmt::format("gives both {} and {}: one kind per criterion", given[0]->key, given[1]->key));
  const KindKey& kind = *given.front();
  out.kind = kind.kind;
  const YAML::Node v = n[kind.key];
  switch (kind.kind) {
    case CriterionKind::kProgramExit: c.reading([&] { s.apply_key(n, "program_exit", file, ""); }); break;
    case CriterionKind::kMaxAbsError:
    case CriterionKind::kMaxAbs: read_signal_bound(c, v, kind, out); break;
    case CriterionKind::kSummary: read_summary(c, v, kind, out); break;
    case CriterionKind::kEvent: read_event(c, v, kind, out); break;
    case CriterionKind::kTiming: read_timing(c, v, kind, out); break;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// The job's logs, each read once, and only when a criterion needs it

// The whole file, or why it could not be read (naming it). Read in one go into a buffer of the
// file's size: an hour's truth.csv is some 30 MB.
std::optional<std::string> read_whole_file(const std::string& path, std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return fmt::format("cannot read {}: {}", path, std::strerror(errno));
  struct stat st {};
  const size_t size_hint = ::fstat(::fileno(f), &st) == 0 && st.st_size > 0 ? static_cast<size_t>(st.st_size) : 0;
  text.resize(size_hint + 1);  // a byte more than its size: a short read then says the end is reached
  size_t used = 0;
  while (true) {
    used += std::fread(text.data() + used, 1, text.size() - used, f);
    if (used < text.size()) break;
    text.resize(text.size() * 2 + 4096);
  }
  const bool failed = std::ferror(f) != 0;
  const int error = errno;
  std::fclose(f);
  text.resize(used);
  if (failed) return fmt::format("cannot read {}: {}", path, std::strerror(error));
  return std::nullopt;
}

std::string path_in(const std::string& dir, const char* name) {
  return dir.empty() ? name : dir.back() == '/' ? dir + name : dir + "/" + name;
}

struct Truth {
  std::vector<std::string> header;
  std::map<std::string, std::vector<double>> columns;  // only those asked for
  const std::vector<double>* column(const std::string& name) const {
    const auto it = columns.find(name);
    return it == columns.end() ? nullptr : &it->second;
  }
};

std::vector<std::string> split_header(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<std::string> out;
  size_t from = 0;
  while (true) {
    const size_t comma = line.find(',', from);
    out.emplace_back(line.substr(from, comma == std::string_view::npos ? std::string_view::npos : comma - from));
    if (comma == std::string_view::npos) break;
    from = comma + 1;
  }
  return out;
}

// truth.csv: a header line, then one row per step. Only the wanted columns are parsed, and a
// row only up to the last of them. A last line without its newline (a log cut mid-write) is
// left out; a short or unreadable row before it is an error.
std::optional<std::string> parse_truth(const std::string& path, const std::set<std::string>& wanted, Truth& out) {
  std::string text;
  if (auto error = read_whole_file(path, text)) return error;
  const char* p = text.data();
  const char* const end = p + text.size();
  const char* header_end = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
  if (header_end == nullptr) header_end = end;
  out.header = split_header(std::string_view(p, static_cast<size_t>(header_end - p)));
  if (out.header.size() == 1 && out.header[0].empty()) return fmt::format("{} has no header line", path);

  std::vector<int> slot_of_column(out.header.size(), -1);
  std::vector<std::vector<double>*> slots;
  size_t last_needed = 0;
  for (size_t i = 0; i < out.header.size(); ++i) {
    if (!wanted.count(out.header[i]) || out.columns.count(out.header[i])) continue;
    slot_of_column[i] = static_cast<int>(slots.size());
    slots.push_back(&out.columns[out.header[i]]);
    last_needed = i;
  }
  if (slots.empty()) return std::nullopt;
  for (auto* column : slots) column->reserve(static_cast<size_t>(end - p) / (8 * out.header.size()) + 16);

  std::vector<double> row(slots.size());
  size_t line_number = 1;
  p = header_end < end ? header_end + 1 : end;
  while (p < end) {
    ++line_number;
    const char* line_end = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    const bool terminated = line_end != nullptr;
    if (!terminated) line_end = end;
    const char* eol = line_end;
    if (eol > p && eol[-1] == '\r') --eol;
    const char* field = p;
    if (!terminated) break;  // a last line cut mid-write: even its numbers may be cut short
    p = line_end + 1;
    if (eol == field) continue;  // a blank line
    std::optional<std::string> problem;
    for (size_t column = 0; column <= last_needed; ++column) {
      const char* comma = static_cast<const char*>(std::memchr(field, ',', static_cast<size_t>(eol - field)));
      const char* field_end = comma != nullptr ? comma : eol;
      if (const int slot = slot_of_column[column]; slot >= 0) {
        double value = 0.0;
        const auto [ptr, ec] = std::from_chars(field, field_end, value);
        if (ec != std::errc() || ptr != field_end) {
          problem = fmt::format("{} line {}: '{}' in column {} is not a number", path, line_number,
                                std::string_view(field, static_cast<size_t>(field_end - field)), out.header[column]);
          break;
        }
        row[static_cast<size_t>(slot)] = value;
      }
      if (comma == nullptr) {
        if (column < last_needed)
          problem = fmt::format("{} line {} has {} columns, the header {}", path, line_number, column + 1, out.header.size());
        break;
      }
      field = comma + 1;
    }
    if (problem) return problem;
    for (size_t i = 0; i < slots.size(); ++i) slots[i]->push_back(row[i]);
  }
  return std::nullopt;
}

struct Event {
  double t_sim_s = 0.0;
  std::string device, event, detail;
};

std::optional<std::string> parse_events(const std::string& path, std::vector<Event>& out) {
  std::string text;
  if (auto error = read_whole_file(path, text)) return error;
  size_t from = 0;
  size_t line_number = 0;
  while (from < text.size()) {
    ++line_number;
    const size_t newline = text.find('\n', from);
    const bool terminated = newline != std::string::npos;
    const size_t to = terminated ? newline : text.size();
    const std::string_view line(text.data() + from, to - from);
    from = to + 1;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    const auto j = nlohmann::json::parse(line.begin(), line.end(), nullptr, false);
    const bool good = j.is_object() && j.contains("t_sim") && j["t_sim"].is_number();
    if (!good) {
      if (!terminated) break;  // the last line, cut short
      return fmt::format("{} line {} is not an event ({{\"t_sim\", \"device\", \"event\", \"detail\"}})", path, line_number);
    }
    const auto text_of = [&](const char* key) { return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : ""; };
    out.push_back(Event{j["t_sim"].get<double>(), text_of("device"), text_of("event"), text_of("detail")});
  }
  return std::nullopt;
}

std::optional<std::string> parse_summary(const std::string& path, nlohmann::json& out) {
  std::string text;
  if (auto error = read_whole_file(path, text)) return error;
  out = nlohmann::json::parse(text, nullptr, false);
  if (out.is_discarded()) return fmt::format("{} is not JSON", path);
  if (!out.is_object()) return fmt::format("{} is not a JSON object", path);
  return std::nullopt;
}

// A log, read on first use; problem: why it could not be (the file named), empty when read.
template <typename T>
struct Loaded {
  bool tried = false;
  T value;
  std::string problem;
};

class JobLogs {
 public:
  JobLogs(std::string run_dir, std::set<std::string> truth_columns) : dir_(std::move(run_dir)), truth_columns_(std::move(truth_columns)) {}

  const Loaded<Truth>& truth() {
    return load(truth_, [&](Truth& t) { return parse_truth(path_in(dir_, "truth.csv"), truth_columns_, t); });
  }
  const Loaded<std::vector<Event>>& events() {
    return load(events_, [&](std::vector<Event>& e) { return parse_events(path_in(dir_, "events.jsonl"), e); });
  }
  const Loaded<nlohmann::json>& summary() {
    return load(summary_, [&](nlohmann::json& s) { return parse_summary(path_in(dir_, "summary.json"), s); });
  }

 private:
  template <typename T, typename Parse>
  static const Loaded<T>& load(Loaded<T>& loaded, Parse&& parse) {
    if (!loaded.tried) {
      loaded.tried = true;
      if (auto problem = parse(loaded.value)) loaded.problem = *problem;
    }
    return loaded;
  }
  std::string dir_;
  std::set<std::string> truth_columns_;
  Loaded<Truth> truth_;
  Loaded<std::vector<Event>> events_;
  Loaded<nlohmann::json> summary_;
};

std::set<std::string> truth_columns_needed(const std::vector<Criterion>& criteria) {
  std::set<std::string> columns;
  for (const auto& c : criteria) {
    if (c.kind != CriterionKind::kMaxAbsError && c.kind != CriterionKind::kMaxAbs) continue;
    columns.insert("t_sim_s");
    columns.insert(c.signal);
  }
  return columns;
}

// ---------------------------------------------------------------------------------------------
// Judging one criterion

// A criterion's result; log_problem: its log could not be read (the job is then invalid).
struct Judged {
  CriterionResult result;
  std::string log_problem;
};

CriterionResult result_for(const Criterion& c) {
  CriterionResult r;
  r.name = c.name;
  r.timing = c.kind == CriterionKind::kTiming;
  return r;
}

Judged unreadable(CriterionResult r, const std::string& problem) {
  r.passed = false;
  r.detail = problem;
  return Judged{std::move(r), problem};
}

Judged judged(CriterionResult r) { return Judged{std::move(r), ""}; }

// " (did you mean 'x'?); there: a, b, c": the keys near a missing one.
std::string nearby_keys(const std::string& word, const std::vector<std::string>& keys) {
  const std::string best = nearest_word(word, keys);
  std::string list;
  for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
  return (best.empty() ? "" : fmt::format(" (did you mean '{}'?)", best)) + (list.empty() ? " (it is empty)" : "; there: " + list);
}

// summary.json's value at a dotted path (a number component indexes a list); or why there is none.
struct Lookup {
  const nlohmann::json* value = nullptr;
  std::string missing;
};

Lookup look_up(const nlohmann::json& root, const std::string& dotted) {
  const nlohmann::json* at = &root;
  std::string walked;
  size_t from = 0;
  while (from <= dotted.size()) {
    const size_t dot = std::min(dotted.find('.', from), dotted.size());
    const std::string part = dotted.substr(from, dot - from);
    const std::string where = walked.empty() ? "summary.json" : fmt::format("summary.json's '{}'", walked);
    const std::string next = walked.empty() ? part : walked + "." + part;
    if (at->is_object()) {
      const auto it = at->find(part);
      if (it == at->end()) {
        std::vector<std::string> keys;
        for (const auto& kv : at->items()) keys.push_back(kv.key());
        return Lookup{nullptr, fmt::format("{} has no key '{}'{}", where, part, nearby_keys(part, keys))};
      }
      at = &*it;
    } else if (at->is_array()) {
      size_t index = 0;
      const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), index);
      if (ec != std::errc() || ptr != part.data() + part.size() || index >= at->size())
        return Lookup{nullptr, fmt::format("{} is a list of {} entries: '{}' is not an index in it", where, at->size(), part)};
      at = &(*at)[index];
    } else {
      return Lookup{nullptr, fmt::format("{} is {}, it has no key '{}'", where, at->dump(), part)};
    }
    walked = next;
    from = dot + 1;
  }
  return Lookup{at, ""};
}

Judged judge_program_exit(const Criterion& c, const JobOutcome& outcome) {
  CriterionResult r = result_for(c);
  r.limit = fmt::format("== {}", c.exit_status);
  if (!outcome.program_exit) {
    r.applicable = false;
    r.passed = true;
    r.detail = "not applicable: the job has no program under test";
    return judged(std::move(r));
  }
  const int status = *outcome.program_exit;
  r.measured = status;
  r.passed = status == c.exit_status;
  std::string how;
  if (outcome.program_stopped_by_campaign)
    how = fmt::format("the program was still running at the job's end and was stopped with SIGTERM (status {})", status);
  else if (status < 0)
    how = fmt::format("the program was killed by signal {} (status {})", -status, status);
  else
    how = fmt::format("the program exited with status {}", status);
  r.detail = fmt::format("{} (limit {})", how, r.limit);
  return judged(std::move(r));
}

Judged judge_max(const Criterion& c, JobLogs& logs) {
  CriterionResult r = result_for(c);
  r.unit = unit_of(c.signal);
  r.limit = "< " + with_unit(number_text(c.below), r.unit);
  const auto& truth = logs.truth();
  if (!truth.problem.empty()) return unreadable(std::move(r), truth.problem);
  const std::vector<double>* time = truth.value.column("t_sim_s");
  if (time == nullptr) return unreadable(std::move(r), "truth.csv has no column t_sim_s");
  const std::vector<double>* values = truth.value.column(c.signal);
  if (values == nullptr) {
    r.detail = fmt::format("truth.csv has no column '{}'{}", c.signal, allowed_words_hint(c.signal, truth.value.header));
    return judged(std::move(r));
  }

  const bool error_from_target = c.kind == CriterionKind::kMaxAbsError;
  const bool wrap = wraps_at_360(c.signal);
  const std::string what =
      error_from_target ? fmt::format("max |{} - {}|", c.signal, number_text(c.target)) : fmt::format("max |{}|", c.signal);
  const bool windowed = c.window_start_s.has_value();
  const double start = c.window_start_s.value_or(-kHuge);
  const double end = c.window_end_s.value_or(kHuge);
  const std::string over =
      windowed ? fmt::format("over [{}, {}] s", number_text(start), number_text(end)) : std::string("over the run");
  const double target = error_from_target ? c.target : 0.0;

  double worst = -1.0;
  double worst_t = 0.0;
  size_t rows = 0;
  for (size_t i = 0; i < time->size(); ++i) {
    const double t = (*time)[i];
    if (t < start - kTimeEpsilon_s || t > end + kTimeEpsilon_s) continue;
    ++rows;
    const double x = (*values)[i];
    if (!std::isfinite(x)) {
      r.detail = fmt::format("{} {}: {} is {} at {} s", what, over, c.signal, x, time_text(t));
      return judged(std::move(r));
    }
    const double error = wrap ? std::fabs(std::remainder(x - target, 360.0)) : std::fabs(x - target);
    if (error > worst) {
      worst = error;
      worst_t = t;
    }
  }
  const double last_t = time->empty() ? 0.0 : time->back();
  if (rows == 0) {
    r.detail = time->empty() ? fmt::format("{} {}: truth.csv has no rows", what, over)
                             : fmt::format("{} {}: truth.csv has no rows there (the run ends at {} s)", what, over, time_text(last_t));
    return judged(std::move(r));
  }
  r.measured = worst;
  const std::string found = fmt::format("{} {} = {} at {} s", what, over, with_unit(measured_text(worst), r.unit), time_text(worst_t));
  if (windowed && last_t < end - kWindowEndSlack_s) {
    r.detail = fmt::format("{}, but the run ends at {} s, before the window's end (limit {})", found, time_text(last_t), r.limit);
    return judged(std::move(r));
  }
  r.passed = worst < c.below;
  r.detail = fmt::format("{} (limit {})", found, r.limit);
  return judged(std::move(r));
}

std::string summary_limit(const Criterion& c) {
  if (c.equals) return "== " + number_text(*c.equals);
  if (c.min && c.max) return fmt::format(">= {} and <= {}", number_text(*c.min), number_text(*c.max));
  if (c.min) return ">= " + number_text(*c.min);
  return "<= " + number_text(c.max.value_or(0.0));
}

Judged judge_summary(const Criterion& c, JobLogs& logs) {
  CriterionResult r = result_for(c);
  r.limit = summary_limit(c);
  const auto& summary = logs.summary();
  if (!summary.problem.empty()) return unreadable(std::move(r), summary.problem);
  const Lookup found = look_up(summary.value, c.key);
  if (found.value == nullptr) {
    r.detail = found.missing;
    return judged(std::move(r));
  }
  if (!found.value->is_number()) {
    r.detail = fmt::format("summary.json's '{}' is {}, not a number (limit {})", c.key, found.value->dump(), r.limit);
    return judged(std::move(r));
  }
  const double v = found.value->get<double>();
  r.measured = v;
  r.passed = (!c.equals || v == *c.equals) && (!c.max || v <= *c.max) && (!c.min || v >= *c.min);
  r.detail = fmt::format("summary.json's {} = {} (limit {})", c.key, measured_text(v), r.limit);
  return judged(std::move(r));
}

Judged judge_timing(const Criterion& c, JobLogs& logs) {
  static const std::string kKey = "timing.step_lateness.p99_s";
  CriterionResult r = result_for(c);
  r.unit = "s";
  r.limit = "< " + with_unit(number_text(c.step_lateness_p99_below_s), r.unit);
  const auto& summary = logs.summary();
  if (!summary.problem.empty()) return unreadable(std::move(r), summary.problem);
  const Lookup found = look_up(summary.value, kKey);
  if (found.value == nullptr || !found.value->is_number()) {
    r.detail = found.value == nullptr ? found.missing : fmt::format("summary.json's '{}' is {}, not a number", kKey, found.value->dump());
    return judged(std::move(r));
  }
  const double p99 = found.value->get<double>();
  r.measured = p99;
  r.passed = p99 < c.step_lateness_p99_below_s;
  r.detail = fmt::format("step lateness p99 = {} (limit {})", with_unit(measured_text(p99), r.unit), r.limit);
  return judged(std::move(r));
}

// A fault_on's fault name: its detail reads "ID:NAME kind=..." (fault_engine.cpp, describe()).
std::string_view fault_name_of(const std::string& detail) {
  const size_t colon = detail.find(':');
  if (colon == std::string::npos) return {};
  const size_t kind = detail.find(" kind=", colon);
  return std::string_view(detail).substr(colon + 1, kind == std::string::npos ? std::string::npos : kind - colon - 1);
}

bool is_fault_event(const Event& e, const char* event, const std::string& fault) {
  return e.device == "faults" && e.event == event && fault_name_of(e.detail) == fault;
}

bool matches(const Event& e, const Criterion& c) {
  return e.event == c.event && (c.device.empty() || e.device == c.device) &&
         (c.detail_contains.empty() || e.detail.find(c.detail_contains) != std::string::npos);
}

std::string describe_event(const Criterion& c) {
  std::string what = c.event;
  if (!c.device.empty()) what += " from " + c.device;
  if (!c.detail_contains.empty()) what += fmt::format(" (detail containing '{}')", c.detail_contains);
  return what;
}

Judged judge_event(const Criterion& c, JobLogs& logs) {
  CriterionResult r = result_for(c);
  r.unit = "s";
  r.limit = fmt::format("within {} s", number_text(c.within_s));
  const auto& loaded = logs.events();
  if (!loaded.problem.empty()) return unreadable(std::move(r), loaded.problem);
  const std::vector<Event>& events = loaded.value;

  // The time counts from the fault's first start, or from the run's start.
  size_t reference = events.size();
  double t0 = 0.0;
  std::string since = "the run's start";
  if (!c.after_fault.empty()) {
    const auto on = std::find_if(events.begin(), events.end(), [&](const Event& e) { return is_fault_event(e, "fault_on", c.after_fault); });
    if (on == events.end()) {
      const bool added = std::any_of(events.begin(), events.end(), [&](const Event& e) { return is_fault_event(e, "fault_added", c.after_fault); });
      r.applicable = false;
      r.passed = true;
      r.detail = fmt::format("not applicable: fault '{}' {} in this job", c.after_fault, added ? "was added but never started" : "did not start");
      return judged(std::move(r));
    }
    reference = static_cast<size_t>(on - events.begin());
    t0 = on->t_sim_s;
    since = fmt::format("{}'s start at {} s", c.after_fault, time_text(t0));
  }

  // The first matching event from then on (not the fault's own fault_on).
  std::optional<double> delay_s;
  for (size_t i = 0; i < events.size() && !delay_s; ++i)
    if (i != reference && events[i].t_sim_s >= t0 - kTimeEpsilon_s && matches(events[i], c)) delay_s = std::max(0.0, events[i].t_sim_s - t0);

  const std::string what = describe_event(c);
  if (!delay_s) {
    r.detail = fmt::format("no {} within {} s of {}", what, number_text(c.within_s), since);
    return judged(std::move(r));
  }
  r.measured = *delay_s;
  r.passed = *delay_s <= c.within_s + kTimeEpsilon_s;
  r.detail = r.passed ? fmt::format("{} {} s after {} (limit {})", what, time_text(*delay_s), since, r.limit)
                      : fmt::format("no {} within {} s of {} (the first came {} s after)", what, number_text(c.within_s), since,
                                    time_text(*delay_s));
  return judged(std::move(r));
}

Judged judge_one(const Criterion& c, const JobOutcome& outcome, JobLogs& logs) {
  switch (c.kind) {
    case CriterionKind::kProgramExit: return judge_program_exit(c, outcome);
    case CriterionKind::kMaxAbsError:
    case CriterionKind::kMaxAbs: return judge_max(c, logs);
    case CriterionKind::kSummary: return judge_summary(c, logs);
    case CriterionKind::kEvent: return judge_event(c, logs);
    case CriterionKind::kTiming: return judge_timing(c, logs);
  }
  return judged(result_for(c));
}

// ---------------------------------------------------------------------------------------------
// The job's verdict

// Why the bridge's run is no verdict on the program: it timed out, was killed or failed.
std::optional<std::string> bridge_problem(const JobOutcome& outcome) {
  const std::string exit = outcome.bridge_exit ? fmt::format("the bridge exited with status {}", *outcome.bridge_exit)
                                               : std::string("the bridge was killed (no exit status)");
  if (outcome.timed_out) {
    const std::string after = outcome.timeout_s ? fmt::format("timed out after {} s", number_text(*outcome.timeout_s)) : "timed out";
    return fmt::format("the job {} ({})", after, exit);
  }
  if (!outcome.bridge_exit || *outcome.bridge_exit != 0) return exit;
  return std::nullopt;
}

void add_once(std::vector<std::string>& reasons, const std::string& reason) {
  if (std::find(reasons.begin(), reasons.end(), reason) == reasons.end()) reasons.push_back(reason);
}

Verdict not_started(const std::vector<Criterion>& criteria, const JobOutcome& outcome) {
  Verdict v;
  v.kind = VerdictKind::kInvalid;
  v.reasons.push_back(outcome.start_error.empty() ? "the job did not start" : "the job did not start: " + outcome.start_error);
  for (const auto& c : criteria) {
    CriterionResult r = result_for(c);
    r.applicable = false;
    r.detail = "not judged: the job did not start";
    v.criteria.push_back(std::move(r));
  }
  return v;
}

Verdict judge(const std::vector<Criterion>& criteria, const JobOutcome& outcome) {
  if (!outcome.started) return not_started(criteria, outcome);
  Verdict v;
  std::vector<std::string> invalid;
  std::vector<std::string> failed;
  if (auto problem = bridge_problem(outcome)) invalid.push_back(*problem);
  JobLogs logs(outcome.run_dir, truth_columns_needed(criteria));
  for (const auto& c : criteria) {
    Judged j = judge_one(c, outcome, logs);
    const CriterionResult& r = j.result;
    if (!j.log_problem.empty())
      add_once(invalid, j.log_problem);
    else if (r.applicable && !r.passed && r.timing)
      invalid.push_back("the bridge missed its own timing budget: " + r.detail);
    else if (r.applicable && !r.passed)
      failed.push_back(r.detail);
    v.criteria.push_back(std::move(j.result));
  }
  if (!invalid.empty()) {
    v.kind = VerdictKind::kInvalid;
    v.reasons = std::move(invalid);
  } else if (!failed.empty()) {
    v.kind = VerdictKind::kFail;
    v.reasons = std::move(failed);
  } else {
    v.kind = VerdictKind::kPass;
  }
  return v;
}

}  // namespace verdict_impl

std::vector<Criterion> parse_criteria(const YAML::Node& list, const std::string& file) {
  std::vector<Criterion> out;
  if (!list || list.IsNull()) return out;
  if (!list.IsSequence())
    throw ConfigError(file, line_of(list), "verdicts", fmt::format("expected a list of criteria, each a name and one kind ({})", verdict_impl::kind_list()));
  std::map<std::string, int> line_of_name;
  for (const auto& n : list) {
    Criterion c = verdict_impl::parse_criterion(n, file);
    if (const auto [first, fresh] = line_of_name.emplace(c.name, c.line); !fresh)
      throw ConfigError(file, c.line, "name", fmt::format("criterion '{}': the name is already used (line {})", c.name, first->second));
    out.push_back(std::move(c));
  }
  return out;
}

Verdict judge_job(const std::vector<Criterion>& criteria, const JobOutcome& outcome) {
  try {
    return verdict_impl::judge(criteria, outcome);
  } catch (const std::exception& e) {
    Verdict v;
    v.kind = VerdictKind::kInvalid;
    v.reasons.push_back(fmt::format("the job could not be judged: {}", e.what()));
    return v;
  } catch (...) {
    Verdict v;
    v.kind = VerdictKind::kInvalid;
    v.reasons.emplace_back("the job could not be judged");
    return v;
  }
}

const char* to_string(VerdictKind v) {
  switch (v) {
    case VerdictKind::kPass: return "pass";
    case VerdictKind::kFail: return "fail";
    case VerdictKind::kInvalid: return "invalid";
  }
  return "invalid";
}

nlohmann::ordered_json verdict_json(const Verdict& verdict) {
  nlohmann::ordered_json criteria = nlohmann::ordered_json::array();
  for (const auto& r : verdict.criteria) {
    nlohmann::ordered_json c;
    c["name"] = r.name;
    c["applicable"] = r.applicable;
    c["passed"] = r.passed;
    c["timing"] = r.timing;
    // JSON has no NaN or infinity: a value that is not finite is written as none.
    c["measured"] = r.measured && std::isfinite(*r.measured) ? nlohmann::ordered_json(*r.measured) : nlohmann::ordered_json(nullptr);
    c["unit"] = r.unit;
    c["limit"] = r.limit;
    c["detail"] = r.detail;
    criteria.push_back(std::move(c));
  }
  nlohmann::ordered_json j;
  j["verdict"] = to_string(verdict.kind);
  j["reasons"] = verdict.reasons;
  j["criteria"] = std::move(criteria);
  return j;
}

}  // namespace lauv::bridge
