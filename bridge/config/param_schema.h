// A declared set of configuration parameters: key, unit, range and description, written
// once and read by the loader (validation and errors) and by `lauv-hil config --describe`.
// Every declared key must be present; unknown keys are errors, with a suggestion.
// Fault parameters (scenario files, the control socket) are declared here too, read under
// the scenario rules below.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "config_error.h"
#include "kinematics.h"

namespace lauv::bridge {

// How a file's keys are walked and how its errors read. Values are read by one rule in
// both, the YAML 1.2 core schema (yaml_core_schema.h): numbers [-+]?digits[.digits][e±digits]
// or a 0x/0o integer, finite; integers as integers (2.0 is not one); true/false only (YAML
// 1.1's yes/no/on/off/y/n are refused with a hint); a quoted value is read as a plain one.
enum class ParamRules {
  // Configuration files: keys in file order; a duplicate or missing key is an error; hints
  // name the full path.
  kConfigFile,
  // Scenario files and control-socket faults: every key is checked before any value is
  // read; values in declaration order (or apply_order()); every key optional; hints list the
  // allowed keys.
  kScenario,
};

class ParamSchema {
 public:
  explicit ParamSchema(ParamRules rules = ParamRules::kConfigFile) : rules_(rules) {}

  // A real number; the file holds value_in_file, the target gets value_in_file * scale
  // (e.g. degrees in the file, radians inside).
  ParamSchema& number(const std::string& key, double* target, double min, double max, const std::string& unit,
                      const std::string& description, double scale = 1.0);
  // The same keys, checks and errors as the double form, for a count the code keeps whole (a
  // baud rate): the value is truncated toward zero as a cast would.
  ParamSchema& number(const std::string& key, int* target, double min, double max, const std::string& unit,
                      const std::string& description);
  // Present only when the file gives it (scenario rules).
  ParamSchema& number(const std::string& key, std::optional<double>* target, double min, double max,
                      const std::string& unit, const std::string& description);
  ParamSchema& integer(const std::string& key, int* target, int min, int max, const std::string& description);
  ParamSchema& integer(const std::string& key, std::optional<int>* target, int min, int max, const std::string& description);
  ParamSchema& unsigned64(const std::string& key, std::uint64_t* target, const std::string& description);
  ParamSchema& boolean(const std::string& key, bool* target, const std::string& description);
  ParamSchema& text(const std::string& key, std::string* target, const std::string& description,
                    std::vector<std::string> allowed = {});
  // One of a fixed list of words, read, checked and described exactly as text() with that list;
  // select(i) is called with the index of the word found (an enum's value, words in its order).
  ParamSchema& word(const std::string& key, std::vector<std::string> allowed, std::function<void(size_t)> select,
                    const std::string& description);
  // One of a fixed list of words; select(i) is called with the index of the word found.
  ParamSchema& choice(const std::string& key, std::vector<std::string> allowed, std::function<void(size_t)> select,
                      const std::string& description);
  ParamSchema& vector3(const std::string& key, sim::Vector3* target, double min, double max, const std::string& unit,
                       const std::string& description);
  // A value with a reader of its own (a CAN frame, hex bytes): read(node, file, path) throws
  // ConfigError.
  ParamSchema& custom(const std::string& key, const std::string& summary,
                      std::function<void(const YAML::Node&, const std::string& file, const std::string& path)> read);
  // A check on the entry declared last, once its value is read: an error message, or empty.
  ParamSchema& check(std::function<std::string()> error);
  // Scenario rules: the order values are read in (so which error comes first), when it is
  // not the order the keys are listed in.
  ParamSchema& apply_order(std::vector<std::string> keys);
  // Marks the entry declared last as optional: left out of the file, its target keeps the
  // value it had (the declared default, shown in --describe).
  ParamSchema& defaulted(const std::string& default_text);
  // A nested mapping; optional sections may be left out of the file.
  ParamSchema& section(const std::string& key, const std::string& description, bool optional = false);
  // A sequence of mappings. resize(n) is called with the element count first; then
  // describe(schema, i) declares the keys of element i.
  void list(const std::string& key, const std::string& description, size_t min_count, size_t max_count,
            std::function<void(size_t)> resize, std::function<void(ParamSchema&, size_t)> describe);

  // Applies a parsed mapping; throws ConfigError naming file, line and key.
  void apply(const YAML::Node& mapping, const std::string& file, const std::string& path = "") const;

  // Scenario rules, a mapping read in stages: its keys alone, then one declared key's value
  // (if the mapping has it).
  void check_keys(const YAML::Node& mapping, const std::string& file, const std::string& path) const;
  void apply_key(const YAML::Node& mapping, const std::string& key, const std::string& file, const std::string& path) const;

  // Human-readable reference of every key (for --describe and the README).
  std::string describe(const std::string& indent = "") const;
  std::vector<std::string> keys() const;  // as declared


 private:
  struct Entry {
    std::string key;
    std::string summary;  // "number [m/s] in [0, 3]: description"
    bool optional = false;
    std::function<void(const YAML::Node&, const std::string& file, const std::string& path)> apply;
    std::shared_ptr<ParamSchema> child;  // sections
    std::function<std::string()> check;
  };
  Entry& add(const std::string& key, std::string summary);
  void apply_config_file(const YAML::Node& mapping, const std::string& file, const std::string& path) const;
  void apply_scenario(const YAML::Node& mapping, const std::string& file, const std::string& path) const;
  void apply_entry(const Entry& e, const YAML::Node& value, const std::string& file, const std::string& path) const;
  ParamRules rules_;
  std::vector<Entry> entries_;
  std::vector<std::string> apply_order_;
};

// Loads a YAML file: a folder, an unreadable file, a syntax error or an alias (see
// yaml_guard.h) is a ConfigError with the line.
YAML::Node load_yaml_file(const std::string& file);
// A mapping key as text; a list or mapping used as a key is a ConfigError.
std::string key_text(const YAML::Node& key, const std::string& file, const std::string& path);

int line_of(const YAML::Node& node);  // 1-based, 0 when unknown
// The word of `allowed` nearest to `word` (edit distance below 4), for "did you mean"; "" when none.
std::string nearest_word(const std::string& word, const std::vector<std::string>& allowed);
// Levenshtein distance, for "did you mean" hints.
size_t edit_distance(const std::string& a, const std::string& b);
// " (did you mean 'x'?) (allowed: a, b)" or " (takes none)": the scenario rules' hint.
std::string allowed_words_hint(const std::string& word, const std::vector<std::string>& allowed);

}  // namespace lauv::bridge
