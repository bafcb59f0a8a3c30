#include "campaign_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "config/config_error.h"
#include "config/param_schema.h"
#include "config/yaml_core_schema.h"

namespace lauv::bridge {
namespace {

namespace fs = std::filesystem;

// A mapping's keys, each one of `allowed` (else the error names it with a did-you-mean).
void check_keys(const YAML::Node& map, const std::string& file, const std::string& path, const std::vector<std::string>& allowed) {
  if (!map.IsMap()) throw ConfigError(file, line_of(map), path, "expected a mapping");
  for (const auto& kv : map) {
    const std::string key = key_text(kv.first, file, path);
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      throw ConfigError(file, line_of(kv.first), path.empty() ? key : path + "." + key,
                        "unknown key" + allowed_words_hint(key, allowed));
  }
}

std::string text_of(const YAML::Node& n, const std::string& file, const std::string& path) {
  if (!n.IsScalar()) throw ConfigError(file, line_of(n), path, "expected text");
  return n.Scalar();
}

double number_of(const YAML::Node& n, const std::string& file, const std::string& path, double min, double max, const char* unit) {
  const CoreScalar c = n.IsScalar() ? core_scalar(n.Scalar()) : CoreScalar{};
  const bool number = n.IsScalar() && (c.kind == CoreKind::kInteger || c.kind == CoreKind::kFloat);
  if (!number) throw ConfigError(file, line_of(n), path, "expected a number");
  if (!(c.number >= min && c.number <= max))
    throw ConfigError(file, line_of(n), path, fmt::format("{} {} is out of range [{}, {}]", c.number, unit, min, max));
  return c.number;
}

long long integer_of(const YAML::Node& n, const std::string& file, const std::string& path, long long min, long long max) {
  const CoreScalar c = n.IsScalar() ? core_scalar(n.Scalar()) : CoreScalar{};
  if (!n.IsScalar() || c.kind != CoreKind::kInteger) throw ConfigError(file, line_of(n), path, "expected a whole number");
  if (c.number < static_cast<double>(min) || c.number > static_cast<double>(max))
    throw ConfigError(file, line_of(n), path, fmt::format("{} is out of range [{}, {}]", c.number, min, max));
  return static_cast<long long>(c.number);
}

std::vector<std::string> text_list(const YAML::Node& n, const std::string& file, const std::string& path, bool allow_empty) {
  if (!n.IsSequence()) throw ConfigError(file, line_of(n), path, "expected a list");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(text_of(n[i], file, fmt::format("{}[{}]", path, i)));
  if (!allow_empty && out.empty()) throw ConfigError(file, line_of(n), path, "the list is empty");
  return out;
}

// An axis value is part of a job id and a folder name: plain characters only.
bool is_plain_name(const std::string& s) {
  return !s.empty() && s.size() <= 64 &&
         std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'; }) &&
         s != "." && s != "..";
}

void read_bridge(const YAML::Node& n, const std::string& file, CampaignSpec& spec) {
  check_keys(n, file, "bridge", {"config", "world", "set"});
  if (n["config"] && n["world"]) throw ConfigError(file, line_of(n), "bridge", "give config or world, not both");
  if (!n["config"] && !n["world"]) throw ConfigError(file, line_of(n), "bridge", "needs config (a vehicle) or world");
  if (n["config"]) spec.config = text_of(n["config"], file, "bridge.config");
  if (n["world"]) spec.world = text_of(n["world"], file, "bridge.world");
  if (n["set"]) {
    spec.sets = text_list(n["set"], file, "bridge.set", true);
    for (std::size_t i = 0; i < spec.sets.size(); ++i)
      if (spec.sets[i].find('=') == std::string::npos)
        throw ConfigError(file, line_of(n["set"][i]), fmt::format("bridge.set[{}]", i), "expected KEY=VALUE");
  }
}

void read_pacing(const YAML::Node& n, const std::string& file, CampaignSpec& spec) {
  if (n.IsMap()) {
    check_keys(n, file, "pacing", {"speedup"});
    if (!n["speedup"]) throw ConfigError(file, line_of(n), "pacing", "expected realtime, fast or {speedup: F}");
    spec.pacing = CampaignPacing::kSpeedup;
    spec.speedup = number_of(n["speedup"], file, "pacing.speedup", 0.1, 100.0, "x");
    return;
  }
  const std::string word = text_of(n, file, "pacing");
  if (word == "realtime") spec.pacing = CampaignPacing::kRealtime;
  else if (word == "fast") spec.pacing = CampaignPacing::kFast;
  else throw ConfigError(file, line_of(n), "pacing", "unknown pacing '" + word + "'" + allowed_words_hint(word, {"realtime", "fast"}) + " (or {speedup: F})");
}

void read_axes(const YAML::Node& n, const std::string& file, CampaignSpec& spec) {
  check_keys(n, file, "axes", {"scenarios", "seeds", "sweeps"});
  spec.scenarios = n["scenarios"] ? text_list(n["scenarios"], file, "axes.scenarios", false) : std::vector<std::string>{"none"};
  std::set<std::string> seen;
  for (std::size_t i = 0; i < spec.scenarios.size(); ++i)
    if (!seen.insert(spec.scenarios[i]).second)
      throw ConfigError(file, line_of(n["scenarios"][i]), fmt::format("axes.scenarios[{}]", i), "'" + spec.scenarios[i] + "' is listed twice");
  if (const YAML::Node seeds = n["seeds"]) {
    if (seeds.IsMap()) {
      check_keys(seeds, file, "axes.seeds", {"from", "to"});
      if (!seeds["from"] || !seeds["to"]) throw ConfigError(file, line_of(seeds), "axes.seeds", "a range needs from and to");
      const long long from = integer_of(seeds["from"], file, "axes.seeds.from", 0, 1LL << 53);
      const long long to = integer_of(seeds["to"], file, "axes.seeds.to", 0, 1LL << 53);
      if (to < from || to - from >= 100000) throw ConfigError(file, line_of(seeds), "axes.seeds", "expected from <= to, at most 100000 seeds");
      for (long long s = from; s <= to; ++s) spec.seeds.push_back(s);
    } else if (seeds.IsSequence()) {
      std::set<long long> distinct;
      for (std::size_t i = 0; i < seeds.size(); ++i) {
        spec.seeds.push_back(integer_of(seeds[i], file, fmt::format("axes.seeds[{}]", i), 0, 1LL << 53));
        if (!distinct.insert(spec.seeds.back()).second)
          throw ConfigError(file, line_of(seeds[i]), fmt::format("axes.seeds[{}]", i), "this seed is listed twice");
      }
      if (spec.seeds.empty()) throw ConfigError(file, line_of(seeds), "axes.seeds", "the list is empty");
    } else {
      throw ConfigError(file, line_of(seeds), "axes.seeds", "expected a list of seeds or {from: A, to: B}");
    }
  } else {
    spec.seeds = {1};
  }
  if (const YAML::Node sweeps = n["sweeps"]) {
    if (!sweeps.IsMap()) throw ConfigError(file, line_of(sweeps), "axes.sweeps", "expected a mapping of named sweeps");
    for (const auto& kv : sweeps) {
      CampaignSweep sweep;
      sweep.name = key_text(kv.first, file, "axes.sweeps");
      const std::string path = "axes.sweeps." + sweep.name;
      if (!is_plain_name(sweep.name) || sweep.name == "scenario" || sweep.name == "seed")
        throw ConfigError(file, line_of(kv.first), path, "a sweep's name is letters, digits, - _ . (not scenario or seed)");
      check_keys(kv.second, file, path, {"key", "values"});
      if (!kv.second["key"] || !kv.second["values"]) throw ConfigError(file, line_of(kv.second), path, "a sweep needs key and values");
      sweep.key = text_of(kv.second["key"], file, path + ".key");
      const YAML::Node values = kv.second["values"];
      if (!values.IsSequence() || values.size() == 0) throw ConfigError(file, line_of(values), path + ".values", "expected a list of values");
      for (std::size_t i = 0; i < values.size(); ++i) {
        // A value as --set takes it: a scalar's text, or a flow list written back ([0.3, 0, 0]).
        if (values[i].IsScalar()) {
          sweep.values.push_back(values[i].Scalar());
        } else {
          YAML::Emitter out;
          out << YAML::Flow << values[i];
          sweep.values.push_back(out.c_str());
        }
      }
      spec.sweeps.push_back(std::move(sweep));
    }
  }
}

void read_program(const YAML::Node& n, const std::string& file, CampaignSpec& spec) {
  check_keys(n, file, "program", {"command", "files", "faketime"});
  if (!n["command"]) throw ConfigError(file, line_of(n), "program", "needs command: [PROGRAM, ARG, ...]");
  spec.program = text_list(n["command"], file, "program.command", false);
  if (n["faketime"]) {
    const CoreScalar c = n["faketime"].IsScalar() ? core_scalar(n["faketime"].Scalar()) : CoreScalar{};
    if (c.kind != CoreKind::kBool) throw ConfigError(file, line_of(n["faketime"]), "program.faketime", "expected true or false");
    spec.faketime = c.boolean;
  }
  if (const YAML::Node files = n["files"]) {
    if (!files.IsSequence()) throw ConfigError(file, line_of(files), "program.files", "expected a list of {template, output}");
    for (std::size_t i = 0; i < files.size(); ++i) {
      const std::string path = fmt::format("program.files[{}]", i);
      check_keys(files[i], file, path, {"template", "output"});
      if (!files[i]["template"] || !files[i]["output"]) throw ConfigError(file, line_of(files[i]), path, "needs template and output");
      CampaignTemplateFile t;
      t.template_path = text_of(files[i]["template"], file, path + ".template");
      t.output = text_of(files[i]["output"], file, path + ".output");
      if (!is_plain_name(t.output)) throw ConfigError(file, line_of(files[i]["output"]), path + ".output", "a plain file name (letters, digits, - _ .)");
      fs::path where = t.template_path;
      if (where.is_relative()) where = fs::path(file).parent_path() / where;
      std::ifstream in(where);
      if (!in) throw ConfigError(file, line_of(files[i]["template"]), path + ".template", "cannot read " + where.string());
      std::ostringstream text;
      text << in.rdbuf();
      t.template_path = where.string();
      t.text = text.str();
      spec.files.push_back(std::move(t));
    }
  }
}

// Every {name} in a command argument or a template is one the job fills.
void check_placeholders(const std::string& text, const CampaignSpec& spec, const std::string& file, int line, const std::string& path) {
  static const std::regex placeholder(R"(\{([^{}]*)\})");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), placeholder); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1].str();
    if (!is_campaign_placeholder(name, spec.files))
      throw ConfigError(file, line, path,
                        "unknown placeholder {" + name + "}" +
                            allowed_words_hint(name, {"job", "job_dir", "run_dir", "tty_dir", "control_socket", "can_interface", "speedup",
                                                      "duration_s", "seed", "campaign_dir", "port0", "port1", "port2", "port3"}));
  }
}

// The byte offset of the first byte that is not part of valid UTF-8, or npos: a campaign's
// names and values go into JSON files and a web page.
std::size_t first_invalid_utf8(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > s.size()) return i;
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return i;
    const std::uint32_t cp = n == 1 ? c
                           : n == 2 ? (c & 0x1Fu) << 6 | (s[i + 1] & 0x3F)
                           : n == 3 ? (c & 0x0Fu) << 12 | (s[i + 1] & 0x3F) << 6 | (s[i + 2] & 0x3F)
                                    : (c & 0x07u) << 18 | (s[i + 1] & 0x3F) << 12 | (s[i + 2] & 0x3F) << 6 | (s[i + 3] & 0x3F);
    const bool overlong = (n == 2 && cp < 0x80) || (n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000);
    if (overlong || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
    i += n;
  }
  return std::string::npos;
}

}  // namespace

bool is_campaign_placeholder(const std::string& name, const std::vector<CampaignTemplateFile>& files) {
  static const std::set<std::string> fixed{"job",   "job_dir",    "run_dir", "tty_dir",      "control_socket", "can_interface",
                                           "speedup", "duration_s", "seed",    "campaign_dir", "port0",          "port1",
                                           "port2",   "port3"};
  if (fixed.count(name) > 0) return true;
  if (name.rfind("file:", 0) == 0)
    return std::any_of(files.begin(), files.end(), [&](const CampaignTemplateFile& f) { return f.output == name.substr(5); });
  return false;
}

double CampaignSpec::job_timeout_s() const {
  if (timeout_s > 0.0) return timeout_s;
  const double speed = pacing == CampaignPacing::kSpeedup ? speedup : 1.0;
  // Fast jobs take a fraction of their virtual time; real-time ones their virtual time / F.
  return (pacing == CampaignPacing::kFast ? duration_s : 2.0 * duration_s / speed) + 60.0;
}

CampaignSpec load_campaign_file(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  CampaignSpec spec;
  spec.file = path;
  {
    std::ifstream in(path);
    std::ostringstream text;
    text << in.rdbuf();
    spec.text = text.str();
  }
  if (const std::size_t bad = first_invalid_utf8(spec.text); bad != std::string::npos)
    throw ConfigError(path, 1 + static_cast<int>(std::count(spec.text.begin(), spec.text.begin() + static_cast<std::ptrdiff_t>(bad), '\n')),
                      "", fmt::format("byte {} is not UTF-8 (a campaign file is UTF-8 text)", bad));
  check_keys(root, path, "", {"name", "bridge", "pacing", "duration_s", "timeout_s", "jobs_at_once", "axes", "program", "verdicts"});
  for (const char* required : {"name", "bridge", "duration_s", "verdicts"})
    if (!root[required]) throw ConfigError(path, line_of(root), required, "missing (a campaign needs name, bridge, duration_s, verdicts)");
  spec.name = text_of(root["name"], path, "name");
  if (!is_plain_name(spec.name)) throw ConfigError(path, line_of(root["name"]), "name", "letters, digits, - _ . only (it names the campaign's folder)");
  read_bridge(root["bridge"], path, spec);
  if (root["pacing"]) read_pacing(root["pacing"], path, spec);
  spec.duration_s = number_of(root["duration_s"], path, "duration_s", 0.1, 1e6, "s");
  if (root["timeout_s"]) spec.timeout_s = number_of(root["timeout_s"], path, "timeout_s", 1.0, 1e7, "s");
  if (root["jobs_at_once"]) spec.jobs_at_once = static_cast<int>(integer_of(root["jobs_at_once"], path, "jobs_at_once", 1, 1024));
  if (root["axes"]) read_axes(root["axes"], path, spec);
  else read_axes(YAML::Node(YAML::NodeType::Map), path, spec);
  for (std::size_t i = 0; i < spec.scenarios.size(); ++i) {
    const std::string& s = spec.scenarios[i];
    const std::string stem = fs::path(s).stem().string();
    if (!is_plain_name(stem))
      throw ConfigError(path, line_of(root["axes"]["scenarios"][i]), fmt::format("axes.scenarios[{}]", i),
                        "a scenario's file name is letters, digits, - _ . (it names the jobs)");
  }
  if (root["program"]) read_program(root["program"], path, spec);
  for (std::size_t i = 0; i < spec.program.size(); ++i)
    check_placeholders(spec.program[i], spec, path, line_of(root["program"]["command"][i]), fmt::format("program.command[{}]", i));
  for (std::size_t i = 0; i < spec.files.size(); ++i)
    check_placeholders(spec.files[i].text, spec, spec.files[i].template_path, 0, spec.files[i].output);
  if (spec.faketime && spec.pacing == CampaignPacing::kFast)
    throw ConfigError(path, line_of(root["program"]["faketime"]), "program.faketime",
                      "scales the program's clocks to the bridge's real-time pace: it needs pacing realtime or {speedup: F}, not fast");
  spec.criteria = parse_criteria(root["verdicts"], path);
  return spec;
}

}  // namespace lauv::bridge
