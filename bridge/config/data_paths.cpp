#include "data_paths.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <fmt/format.h>

namespace lauv::bridge {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDefaultConfig = "config/lauv.yaml";
constexpr const char* kMagneticModelFile = "wmm2025.wmm";

std::string env_or_empty(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? value : "";
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// Step 3's PREFIX/share/lauv-hil ("" when the executable's folder is unknown).
std::string install_data_dir() {
  const std::string exe = executable_dir();
  if (exe.empty()) return "";
  return (fs::path(exe).parent_path() / "share" / "lauv-hil").string();
}

// Step 4 applies only to the build's own executables: an installed copy never falls back to the
// source tree (which would hide a file missing from the install). The build marks its tree with
// BUILD/share/lauv-hil-source-tree (the source folder's path) beside BUILD/bin/, so no path of the
// build machine is compiled into the binaries.
std::string build_source_tree() {
  const std::string exe = executable_dir();
  if (exe.empty()) return "";
  std::ifstream marker(fs::path(exe).parent_path() / "share" / "lauv-hil-source-tree");
  std::string source_dir;
  if (!marker || !std::getline(marker, source_dir)) return "";
  std::error_code ec;
  return fs::is_directory(source_dir, ec) ? source_dir : "";
}

// The build's converted magnetic model (BUILD/share/magnetic), for the build's executables.
std::string build_magnetic_dir() {
  return (fs::path(executable_dir()).parent_path() / "share" / "magnetic").string();
}

}  // namespace

std::string executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "" : exe.parent_path().string();
}

std::vector<std::string> data_file_candidates(const std::string& relative) {
  std::vector<std::string> out;
  out.push_back((fs::current_path() / relative).lexically_normal().string());
  if (const std::string data = env_or_empty("LAUV_HIL_DATA"); !data.empty())
    out.push_back((fs::path(data) / relative).lexically_normal().string());
  if (const std::string share = install_data_dir(); !share.empty())
    out.push_back((fs::path(share) / relative).lexically_normal().string());
  if (const std::string source = build_source_tree(); !source.empty())
    out.push_back((fs::path(source) / relative).lexically_normal().string());
  return out;
}

std::optional<std::string> find_data_file(const std::string& relative) {
  for (const std::string& candidate : data_file_candidates(relative)) {
    if (is_file(candidate)) return candidate;
  }
  return std::nullopt;
}

std::string require_data_file(const std::string& relative) {
  if (auto found = find_data_file(relative)) return *found;
  std::string searched;
  for (const std::string& candidate : data_file_candidates(relative)) searched += (searched.empty() ? "" : ", ") + candidate;
  const std::string data = env_or_empty("LAUV_HIL_DATA");
  throw DataFileError(fmt::format("{} not found (searched {}; LAUV_HIL_DATA is {}): run from a checkout, install lauv-hil, "
                                "set LAUV_HIL_DATA to a folder holding {} or name the file",
                                relative, searched, data.empty() ? "unset" : "'" + data + "'", relative));
}

std::string resolve_config_argument(const std::string& given) {
  if (given.empty()) return require_data_file(kDefaultConfig);
  if (is_file(given)) return given;
  const bool bare_name = given.find('/') == std::string::npos && given != "." && given != "..";
  if (!bare_name) return given;
  const bool has_extension = fs::path(given).extension() == ".yaml" || fs::path(given).extension() == ".yml";
  if (auto found = find_data_file("config/" + given)) return *found;
  if (!has_extension) {
    if (auto found = find_data_file("config/" + given + ".yaml")) return *found;
  }
  return given;  // the loader's "cannot open" names it
}

std::string resolve_world_argument(const std::string& given) {
  if (is_file(given)) return given;
  const bool bare_name = given.find('/') == std::string::npos && given != "." && given != "..";
  if (!bare_name) return given;
  if (auto found = find_data_file("config/worlds/" + given)) return *found;
  if (fs::path(given).extension() != ".yaml")
    if (auto found = find_data_file("config/worlds/" + given + ".yaml")) return *found;
  return given;  // the loader's "cannot open" names it
}

std::string resolve_scenario_argument(const std::string& given) {
  if (is_file(given)) return given;
  const bool bare_name = !given.empty() && given.find('/') == std::string::npos && given != "." && given != "..";
  if (bare_name) {
    if (auto found = find_data_file("config/scenarios/" + given)) return *found;
    const auto extension = fs::path(given).extension();
    if (extension != ".yaml" && extension != ".yml")
      if (auto found = find_data_file("config/scenarios/" + given + ".yaml")) return *found;
  }
  std::string searched;
  if (bare_name)
    for (const std::string& candidate : data_file_candidates("config/scenarios/" + given +
                                                             (fs::path(given).extension() == ".yaml" ? "" : "[.yaml]")))
      searched += ", " + candidate;
  throw DataFileError(fmt::format("'{}': no such file{}{}", given, bare_name ? " (searched " : "",
                                  bare_name ? searched.substr(2) + "; see config/scenarios/ for the shipped ones)" : ""));
}

std::string magnetic_model_search_dir() {
  if (const std::string env = env_or_empty("LAUV_HIL_MAGNETIC_PATH"); !env.empty()) return env;
  std::vector<std::string> dirs;
  if (const std::string data = env_or_empty("LAUV_HIL_DATA"); !data.empty()) dirs.push_back((fs::path(data) / "magnetic").string());
  const std::string share = install_data_dir();
  if (!share.empty()) dirs.push_back((fs::path(share) / "magnetic").string());
  if (!build_source_tree().empty()) dirs.push_back(build_magnetic_dir());
  for (const std::string& dir : dirs) {
    if (is_file(fs::path(dir) / kMagneticModelFile)) return dir;
  }
  if (!share.empty()) return (fs::path(share) / "magnetic").string();
  return "share/lauv-hil/magnetic";
}

std::string web_page_dir(std::vector<std::string>* searched) {
  std::vector<std::string> dirs;
  if (const std::string data = env_or_empty("LAUV_HIL_DATA"); !data.empty()) dirs.push_back((fs::path(data) / "web").string());
  if (const std::string share = install_data_dir(); !share.empty()) dirs.push_back((fs::path(share) / "web").string());
  if (const std::string source = build_source_tree(); !source.empty())
    dirs.push_back((fs::path(source) / "bridge" / "web" / "page").string());
  if (searched != nullptr) *searched = dirs;
  for (const std::string& dir : dirs)
    if (is_file(fs::path(dir) / "index.html")) return dir;
  return "";
}

std::string chart_js_path() {
  if (const std::string env = env_or_empty("LAUV_HIL_CHART_JS"); !env.empty()) return env;
  return "/usr/share/javascript/chart.js/chart.min.js";
}

std::string tool_command(const std::string& name) {
  if (const std::string source = build_source_tree(); !source.empty()) return (fs::path(source) / "tools" / name).string();
  return "lauv-hil-" + name;
}

std::string install_hint(const std::string& debian_package) {
  std::string hint = "apt-get install " + debian_package;
  if (const std::string source = build_source_tree(); !source.empty())
    hint += ", or run " + (fs::path(source) / "tools" / "install-deps").string();
  return hint;
}

}  // namespace lauv::bridge
