// A declared set of configuration parameters: key, unit, range and description, written
// once and read by the loader (validation and errors) and by `lauv-hil config --describe`.
// Every declared key must be present; unknown keys are errors, with a suggestion.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "config_error.h"
#include "kinematics.h"

namespace lauv::bridge {

class ParamSchema {
 public:
  ParamSchema() = default;

  // A real number; the file holds value_in_file, the target gets value_in_file * scale
  // (e.g. degrees in the file, radians inside).
  ParamSchema& number(const std::string& key, double* target, double min, double max, const std::string& unit,
                      const std::string& description, double scale = 1.0);
  // The same keys, checks and errors as the double form, for a count the code keeps whole (a
  // baud rate): the value is truncated toward zero as a cast would.
  ParamSchema& number(const std::string& key, int* target, double min, double max, const std::string& unit,
                      const std::string& description);
  ParamSchema& integer(const std::string& key, int* target, int min, int max, const std::string& description);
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

  // Human-readable reference of every key (for --describe and the README).
  std::string describe(const std::string& indent = "") const;

 private:
  struct Entry {
    std::string key;
    std::string summary;  // "number [m/s] in [0, 3]: description"
    bool optional = false;
    std::function<void(const YAML::Node&, const std::string& file, const std::string& path)> apply;
    std::shared_ptr<ParamSchema> child;  // sections
  };
  Entry& add(const std::string& key, std::string summary);
  std::vector<Entry> entries_;
};

// Loads a YAML file: a folder, an unreadable file, a syntax error or an alias (see
// yaml_guard.h) is a ConfigError with the line.
YAML::Node load_yaml_file(const std::string& file);
// A mapping key as text; a list or mapping used as a key is a ConfigError.
std::string key_text(const YAML::Node& key, const std::string& file, const std::string& path);

int line_of(const YAML::Node& node);  // 1-based, 0 when unknown
// Levenshtein distance, for "did you mean" hints.
size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace lauv::bridge
