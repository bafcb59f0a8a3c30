#include "yaml_to_json.h"

#include <cmath>

#include <fmt/format.h>

#include "config/yaml_core_schema.h"
#include "config/yaml_guard.h"

namespace lauv::bridge {
namespace {

std::string where(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? fmt::format("line {}", mark.line + 1) : std::string("(unknown line)");
}

nlohmann::json scalar_to_json(const YAML::Node& node) {
  const std::string& text = node.Scalar();
  if (node.Tag() != "?") return text;  // quoted ("!") or explicitly tagged: as written
  const CoreScalar c = core_scalar(text);
  switch (c.kind) {
    case CoreKind::kNull: return nullptr;
    case CoreKind::kBool: return c.boolean;
    case CoreKind::kInteger: return c.signed_value ? nlohmann::json(*c.signed_value) : nlohmann::json(*c.unsigned_value);
    case CoreKind::kFloat:
      if (std::isfinite(c.number)) return c.number;
      if (std::isnan(c.number) || text.find_first_of("iI") != std::string::npos)
        throw YamlConversionError(fmt::format("{}: {} cannot be written in JSON (no inf or nan there)", where(node), text));
      throw YamlConversionError(fmt::format("{}: {} is too large for JSON", where(node), text));
    case CoreKind::kText: return text;
  }
  return text;
}

}  // namespace

namespace {
// Bounds for a tree built in memory (a node graph with aliases can be cyclic or expand
// exponentially): files are checked for aliases first, this holds for any node.
constexpr int kMaxJsonDepth = 256;
constexpr std::size_t kMaxJsonNodes = 1'000'000;

struct ConversionBudget {
  std::size_t nodes = 0;
};

nlohmann::json convert(const YAML::Node& node, int depth, ConversionBudget& budget) {
  if (depth > kMaxJsonDepth)
    throw YamlConversionError(fmt::format("{}: nested deeper than {} levels (or an alias inside itself)", where(node), kMaxJsonDepth));
  if (++budget.nodes > kMaxJsonNodes)
    throw YamlConversionError(fmt::format("{}: more than {} values (an alias expanding without bound?)", where(node), kMaxJsonNodes));
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null: return nullptr;
    case YAML::NodeType::Scalar: return scalar_to_json(node);
    case YAML::NodeType::Sequence: {
      nlohmann::json array = nlohmann::json::array();
      for (const auto& item : node) array.push_back(convert(item, depth + 1, budget));
      return array;
    }
    case YAML::NodeType::Map: {
      nlohmann::json object = nlohmann::json::object();
      for (const auto& entry : node) {
        if (!entry.first.IsScalar())
          throw YamlConversionError(fmt::format("{}: a key must be a plain name, not a list or a map", where(entry.first)));
        const std::string& key = entry.first.Scalar();
        if (object.contains(key)) throw YamlConversionError(fmt::format("{}: key \"{}\" appears twice", where(entry.first), key));
        object[key] = convert(entry.second, depth + 1, budget);
      }
      return object;
    }
  }
  return nullptr;
}
}  // namespace

nlohmann::json yaml_to_json(const YAML::Node& node) {
  ConversionBudget budget;
  return convert(node, 0, budget);
}

nlohmann::json yaml_file_to_json(const std::string& path) {
  std::string text;
  if (const auto error = read_yaml_text(path, text)) throw YamlConversionError(fmt::format("{}: {}", path, *error));
  YAML::Node root;
  try {
    if (const auto alias = first_yaml_alias(text))
      throw YamlConversionError(fmt::format("{}: line {}: {}", path, alias->line, yaml_alias_message()));
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw YamlConversionError(fmt::format("{}: line {}: {}", path, e.mark.line + 1, yaml_error_message(e)));
  }
  try {
    return yaml_to_json(root);
  } catch (const YamlConversionError& e) {
    throw YamlConversionError(fmt::format("{}: {}", path, e.what()));
  }
}

}  // namespace lauv::bridge
