#include "param_schema.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "yaml_core_schema.h"
#include "yaml_guard.h"

namespace lauv::bridge {

ConfigError::ConfigError(const std::string& file, int line, const std::string& key, const std::string& message)
    : std::runtime_error(fmt::format("{}:{}: {}{}", file, line, key.empty() ? "" : "'" + key + "': ", message)),
      file_(file),
      line_(line),
      key_(key),
      message_(message) {}

ConfigError ConfigError::in_override(const std::string& key, const std::string& value, const std::string& message) {
  ConfigError e("", 0, key, message);
  static_cast<std::runtime_error&>(e) = std::runtime_error(fmt::format("--set {}={}: {}", key, value, message));
  e.file_ = fmt::format("--set {}={}", key, value);
  return e;
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

int line_of(const YAML::Node& node) {
  const int line = node.Mark().line;
  return line >= 0 ? line + 1 : 0;
}

YAML::Node load_yaml_file(const std::string& file) {
  std::string text;
  if (const auto error = read_yaml_text(file, text)) throw ConfigError(file, 0, "", *error);
  try {
    if (const auto alias = first_yaml_alias(text)) throw ConfigError(file, alias->line, "", yaml_alias_message());
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", yaml_error_message(e));
  }
}

std::string key_text(const YAML::Node& key, const std::string& file, const std::string& path) {
  if (!key.IsScalar()) throw ConfigError(file, line_of(key), path, "a key must be a plain name, not a list or a mapping");
  return key.Scalar();
}

namespace {
std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// The one rule for values, whichever ParamRules a schema has: the YAML 1.2 core schema
// (yaml_core_schema.h). A quoted value is read the same as a plain one.
double core_number(const YAML::Node& n, const std::string& file, const std::string& path) {
  if (!n.IsScalar()) throw ConfigError(file, line_of(n), path, "expected a number");
  const CoreScalar c = core_scalar(n.Scalar());
  if (c.kind != CoreKind::kInteger && c.kind != CoreKind::kFloat)
    throw ConfigError(file, line_of(n), path, fmt::format("expected a number, got '{}'", n.Scalar()));
  if (!std::isfinite(c.number)) throw ConfigError(file, line_of(n), path, fmt::format("expected a finite number, got '{}'", n.Scalar()));
  return c.number;
}

double checked_number(const YAML::Node& n, const std::string& file, const std::string& path, double min, double max,
                      const std::string& unit) {
  const double v = core_number(n, file, path);
  if (v < min || v > max)
    throw ConfigError(file, line_of(n), path, fmt::format("{}{} is out of range [{}, {}]", v, unit.empty() ? "" : " " + unit, min, max));
  return v;
}

CoreScalar core_integer(const YAML::Node& n, const std::string& file, const std::string& path, const char* what) {
  if (!n.IsScalar()) throw ConfigError(file, line_of(n), path, fmt::format("expected {}", what));
  const CoreScalar c = core_scalar(n.Scalar());
  if (c.kind != CoreKind::kInteger) throw ConfigError(file, line_of(n), path, fmt::format("expected {}, got '{}'", what, n.Scalar()));
  return c;
}

int checked_integer(const YAML::Node& n, const std::string& file, const std::string& path, int min, int max) {
  const CoreScalar c = core_integer(n, file, path, "an integer");
  if (!c.signed_value || *c.signed_value < min || *c.signed_value > max)
    throw ConfigError(file, line_of(n), path, fmt::format("{} is out of range [{}, {}]", n.Scalar(), min, max));
  return static_cast<int>(*c.signed_value);
}

bool core_boolean(const YAML::Node& n, const std::string& file, const std::string& path) {
  const std::string s = n.IsScalar() ? n.Scalar() : "";
  const CoreScalar c = core_scalar(s);
  if (n.IsScalar() && c.kind == CoreKind::kBool) return c.boolean;
  if (is_yaml11_boolean_word(s))
    throw ConfigError(file, line_of(n), path, fmt::format("expected true or false, got '{}' (text in YAML 1.2: write true or false)", s));
  throw ConfigError(file, line_of(n), path, n.IsScalar() ? fmt::format("expected true or false, got '{}'", s) : "expected true or false");
}

std::string scalar_text(const YAML::Node& n, const std::string& file, const std::string& path) {
  if (!n.IsScalar()) throw ConfigError(file, line_of(n), path, "expected text");
  return n.Scalar();
}
}  // namespace

std::string nearest_word(const std::string& word, const std::vector<std::string>& allowed) {
  std::string best;
  size_t best_d = 4;
  for (const auto& a : allowed) {
    const size_t d = edit_distance(word, a);
    if (d < best_d) {
      best_d = d;
      best = a;
    }
  }
  return best;
}

std::string allowed_words_hint(const std::string& word, const std::vector<std::string>& allowed) {
  const std::string best = nearest_word(word, allowed);
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  return (best.empty() ? "" : fmt::format(" (did you mean '{}'?)", best)) + (list.empty() ? " (takes none)" : " (allowed: " + list + ")");
}

ParamSchema::Entry& ParamSchema::add(const std::string& key, std::string summary) {
  entries_.push_back(Entry{key, std::move(summary), false, {}, nullptr, {}});
  return entries_.back();
}

ParamSchema& ParamSchema::number(const std::string& key, double* target, double min, double max, const std::string& unit,
                                 const std::string& description, double scale) {
  add(key, fmt::format("number [{}] in [{}, {}]: {}", unit, min, max, description)).apply =
      [=](const YAML::Node& n, const std::string& file, const std::string& path) {
        *target = checked_number(n, file, path, min, max, unit) * scale;
      };
  return *this;
}

ParamSchema& ParamSchema::number(const std::string& key, std::optional<double>* target, double min, double max,
                                 const std::string& unit, const std::string& description) {
  add(key, fmt::format("number [{}] in [{}, {}]: {}", unit, min, max, description)).apply =
      [=](const YAML::Node& n, const std::string& file, const std::string& path) {
        *target = checked_number(n, file, path, min, max, unit);
      };
  entries_.back().optional = true;
  return *this;
}

ParamSchema& ParamSchema::integer(const std::string& key, int* target, int min, int max, const std::string& description) {
  add(key, fmt::format("integer in [{}, {}]: {}", min, max, description)).apply =
      [=](const YAML::Node& n, const std::string& file, const std::string& path) {
        *target = checked_integer(n, file, path, min, max);
      };
  return *this;
}

ParamSchema& ParamSchema::integer(const std::string& key, std::optional<int>* target, int min, int max,
                                  const std::string& description) {
  auto value = std::make_shared<int>(0);
  integer(key, value.get(), min, max, description);
  auto& e = entries_.back();
  e.apply = [read = e.apply, value, target](const YAML::Node& n, const std::string& file, const std::string& path) {
    read(n, file, path);
    *target = *value;
  };
  entries_.back().optional = true;
  return *this;
}

ParamSchema& ParamSchema::unsigned64(const std::string& key, std::uint64_t* target, const std::string& description) {
  add(key, fmt::format("unsigned integer: {}", description)).apply = [=](const YAML::Node& n, const std::string& file,
                                                                        const std::string& path) {
    const CoreScalar c = core_integer(n, file, path, "an unsigned integer");
    if (!c.unsigned_value) throw ConfigError(file, line_of(n), path, fmt::format("expected an unsigned integer, got '{}'", n.Scalar()));
    *target = *c.unsigned_value;
  };
  return *this;
}

ParamSchema& ParamSchema::boolean(const std::string& key, bool* target, const std::string& description) {
  add(key, fmt::format("true/false: {}", description)).apply = [=](const YAML::Node& n, const std::string& file,
                                                                 const std::string& path) {
    *target = core_boolean(n, file, path);
  };
  return *this;
}

ParamSchema& ParamSchema::number(const std::string& key, int* target, double min, double max, const std::string& unit,
                                 const std::string& description) {
  add(key, fmt::format("number [{}] in [{}, {}]: {}", unit, min, max, description)).apply =
      [=](const YAML::Node& n, const std::string& file, const std::string& path) {
        *target = static_cast<int>(checked_number(n, file, path, min, max, unit));
      };
  return *this;
}

namespace {
std::string text_summary(const std::string& description, const std::vector<std::string>& allowed) {
  std::string summary = "text: " + description;
  if (!allowed.empty()) summary += fmt::format(" (one of: {})", fmt::join(allowed, ", "));
  return summary;
}

// The index of `v` in `allowed` (any text when the list is empty: 0).
size_t allowed_index(const std::string& v, const std::vector<std::string>& allowed, const YAML::Node& n,
                     const std::string& file, const std::string& path) {
  if (allowed.empty()) return 0;
  const auto found = std::find(allowed.begin(), allowed.end(), v);
  if (found == allowed.end())
    throw ConfigError(file, line_of(n), path, fmt::format("'{}' is not one of: {}", v, fmt::join(allowed, ", ")));
  return static_cast<size_t>(found - allowed.begin());
}
}  // namespace

ParamSchema& ParamSchema::text(const std::string& key, std::string* target, const std::string& description,
                               std::vector<std::string> allowed) {
  add(key, text_summary(description, allowed)).apply = [=](const YAML::Node& n, const std::string& file,
                                                          const std::string& path) {
    const auto v = scalar_text(n, file, path);
    allowed_index(v, allowed, n, file, path);
    *target = v;
  };
  return *this;
}

ParamSchema& ParamSchema::word(const std::string& key, std::vector<std::string> allowed, std::function<void(size_t)> select,
                               const std::string& description) {
  add(key, text_summary(description, allowed)).apply = [=](const YAML::Node& n, const std::string& file,
                                                          const std::string& path) {
    select(allowed_index(scalar_text(n, file, path), allowed, n, file, path));
  };
  return *this;
}

ParamSchema& ParamSchema::choice(const std::string& key, std::vector<std::string> allowed,
                                 std::function<void(size_t)> select, const std::string& description) {
  const std::string summary = fmt::format("one of {}: {}", fmt::join(allowed, ", "), description);
  add(key, summary).apply = [=](const YAML::Node& n, const std::string& file, const std::string& path) {
    const auto v = scalar_text(n, file, path);
    const auto found = std::find(allowed.begin(), allowed.end(), v);
    if (found == allowed.end())
      throw ConfigError(file, line_of(n), path, fmt::format("'{}' is not one of{}", v, allowed_words_hint(v, allowed)));
    select(static_cast<size_t>(found - allowed.begin()));
  };
  return *this;
}

ParamSchema& ParamSchema::vector3(const std::string& key, sim::Vector3* target, double min, double max,
                                  const std::string& unit, const std::string& description) {
  add(key, fmt::format("[x, y, z] [{}], each in [{}, {}]: {}", unit, min, max, description)).apply =
      [=](const YAML::Node& n, const std::string& file, const std::string& path) {
        if (!n.IsSequence() || n.size() != 3)
          throw ConfigError(file, line_of(n), path, "expected a list of three numbers [x, y, z]");
        for (size_t i = 0; i < 3; ++i)
          (*target)(static_cast<Eigen::Index>(i)) = checked_number(n[i], file, fmt::format("{}[{}]", path, i), min, max, unit);
      };
  return *this;
}

ParamSchema& ParamSchema::custom(const std::string& key, const std::string& summary,
                                 std::function<void(const YAML::Node&, const std::string&, const std::string&)> read) {
  add(key, summary).apply = std::move(read);
  return *this;
}

ParamSchema& ParamSchema::check(std::function<std::string()> error) {
  if (!entries_.empty()) entries_.back().check = std::move(error);
  return *this;
}

ParamSchema& ParamSchema::apply_order(std::vector<std::string> keys) {
  apply_order_ = std::move(keys);
  return *this;
}

std::vector<std::string> ParamSchema::keys() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.key);
  return out;
}

ParamSchema& ParamSchema::defaulted(const std::string& default_text) {
  if (!entries_.empty()) {
    entries_.back().optional = true;
    entries_.back().summary += " (default " + default_text + ")";
  }
  return *this;
}

ParamSchema& ParamSchema::section(const std::string& key, const std::string& description, bool optional) {
  auto child = std::make_shared<ParamSchema>(rules_);
  Entry& e = add(key, description);
  e.optional = optional;
  e.child = child;
  e.apply = [child](const YAML::Node& n, const std::string& file, const std::string& path) { child->apply(n, file, path); };
  return *child;
}

void ParamSchema::list(const std::string& key, const std::string& description, size_t min_count, size_t max_count,
                       std::function<void(size_t)> resize, std::function<void(ParamSchema&, size_t)> describe_element) {
  // For --describe: one element's keys.
  auto example = std::make_shared<ParamSchema>();
  {
    // Describe against throwaway storage so the reference shows the element's keys.
    resize(1);
    describe_element(*example, 0);
  }
  Entry& e = add(key, fmt::format("list of {}..{} entries: {}", min_count, max_count, description));
  e.child = example;
  e.apply = [=](const YAML::Node& n, const std::string& file, const std::string& path) {
    if (!n.IsSequence()) throw ConfigError(file, line_of(n), path, "expected a list");
    if (n.size() < min_count || n.size() > max_count)
      throw ConfigError(file, line_of(n), path,
                        fmt::format("has {} entries, expected {}..{}", n.size(), min_count, max_count));
    resize(n.size());
    for (size_t i = 0; i < n.size(); ++i) {
      ParamSchema element;
      describe_element(element, i);
      element.apply(n[i], file, fmt::format("{}[{}]", path, i));
    }
  };
}

void ParamSchema::apply(const YAML::Node& mapping, const std::string& file, const std::string& path) const {
  if (rules_ == ParamRules::kScenario) {
    apply_scenario(mapping, file, path);
  } else {
    apply_config_file(mapping, file, path);
  }
}

void ParamSchema::apply_entry(const Entry& e, const YAML::Node& value, const std::string& file, const std::string& path) const {
  e.apply(value, file, path);
  if (e.check) {
    const std::string error = e.check();
    if (!error.empty()) throw ConfigError(file, line_of(value), path, error);
  }
}

void ParamSchema::check_keys(const YAML::Node& mapping, const std::string& file, const std::string& path) const {
  if (!mapping.IsMap()) throw ConfigError(file, line_of(mapping), path, "expected a mapping");
  const std::vector<std::string> allowed = keys();
  for (const auto& kv : mapping) {
    if (!kv.first.IsScalar()) throw ConfigError(file, line_of(kv.first), path, "a key must be a plain name, not a list or a mapping");
    const std::string& key = kv.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      throw ConfigError(file, line_of(kv.first), join(path, key), "unknown key" + allowed_words_hint(key, allowed));
  }
}

void ParamSchema::apply_key(const YAML::Node& mapping, const std::string& key, const std::string& file,
                            const std::string& path) const {
  const auto entry = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; });
  if (entry == entries_.end()) return;
  if (const YAML::Node value = mapping[key]) apply_entry(*entry, value, file, join(path, key));
}

void ParamSchema::apply_scenario(const YAML::Node& mapping, const std::string& file, const std::string& path) const {
  check_keys(mapping, file, path);
  for (const auto& key : apply_order_.empty() ? keys() : apply_order_) apply_key(mapping, key, file, path);
}

void ParamSchema::apply_config_file(const YAML::Node& mapping, const std::string& file, const std::string& path) const {
  if (!mapping.IsMap()) throw ConfigError(file, line_of(mapping), path, "expected a mapping of keys");
  std::set<std::string> seen;
  for (auto it = mapping.begin(); it != mapping.end(); ++it) {
    const std::string key = key_text(it->first, file, path);
    const std::string full = join(path, key);
    // A key merged in from an extending file is a new node without a mark: its value has one.
    const int key_line = line_of(it->first) != 0 ? line_of(it->first) : line_of(it->second);
    if (!seen.insert(key).second) throw ConfigError(file, key_line, full, "duplicate key");
    const auto entry = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; });
    if (entry == entries_.end()) {
      std::string hint;
      size_t best = 4;
      for (const auto& e : entries_) {
        const size_t d = edit_distance(key, e.key);
        if (d < best) {
          best = d;
          hint = fmt::format(" (did you mean '{}'?)", join(path, e.key));
        }
      }
      throw ConfigError(file, key_line, full, "unknown key" + hint);
    }
    apply_entry(*entry, it->second, file, full);
  }
  for (const auto& e : entries_) {
    if (!e.optional && !seen.count(e.key))
      throw ConfigError(file, line_of(mapping), join(path, e.key), "missing key (" + e.summary + ")");
  }
}

std::string ParamSchema::describe(const std::string& indent) const {
  std::string out;
  for (const auto& e : entries_) {
    const bool says_default = e.summary.find("(default ") != std::string::npos;
    out += fmt::format("{}{}: {}{}\n", indent, e.key, e.summary, e.optional && !says_default ? " (optional)" : "");
    if (e.child) out += e.child->describe(indent + "  ");
  }
  return out;
}

}  // namespace lauv::bridge
