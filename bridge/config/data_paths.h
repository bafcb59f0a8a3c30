// Where lauv-hil finds the files it ships (config/lauv.yaml, can-defs/lauv.dbc, config/scenarios/,
// the magnetic model) when the user names none, so an installed binary works from any folder.
// A file the user names (--config PATH, --dbc PATH) is used as given; a shipped file RELATIVE is
// the first of, in this order (README "Install, package, service"):
//   1. ./RELATIVE            the current folder is a checkout
//   2. $LAUV_HIL_DATA/RELATIVE
//   3. PREFIX/share/lauv-hil/RELATIVE, PREFIX being the folder above the executable's bin/
//   4. the source tree of the build, only for executables in that build's bin/ folder (found
//      through BUILD/share/lauv-hil-source-tree: no build path is compiled in)
// Output (runs/) stays relative to the current folder.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace lauv::bridge {

// A shipped file found nowhere: names it and every place searched (lauv-hil: exit status 2).
class DataFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The candidate paths of RELATIVE, in search order (steps that do not apply left out).
std::vector<std::string> data_file_candidates(const std::string& relative);
// The first candidate that exists, or nothing.
std::optional<std::string> find_data_file(const std::string& relative);
// The same, or a DataFileError naming RELATIVE and every place searched.
std::string require_data_file(const std::string& relative);

// --config as given: empty is the default config/lauv.yaml (searched); an existing path is used as
// is; a bare NAME or NAME.yaml that is not a file here is config/NAME[.yaml] searched (so
// `--config lauv-bench` and the service's instance names work anywhere); anything else as given.
std::string resolve_config_argument(const std::string& given);
// --world as given: an existing path, else a bare NAME[.yaml] is config/worlds/NAME[.yaml] searched.
std::string resolve_world_argument(const std::string& given);
// --scenario as given: an existing path, else a bare NAME[.yaml] is config/scenarios/NAME[.yaml]
// searched; found nowhere: a DataFileError naming every place searched.
std::string resolve_scenario_argument(const std::string& given);

// The magnetic model folder: $LAUV_HIL_MAGNETIC_PATH, else the first of $LAUV_HIL_DATA/magnetic,
// PREFIX/share/lauv-hil/magnetic and (from the build's bin/) the build's share/magnetic that holds
// the model; none: the install one (the loader's error names it).
std::string magnetic_model_search_dir();

// The live view's page (`run --web`): the first folder holding index.html of $LAUV_HIL_DATA/web,
// PREFIX/share/lauv-hil/web and (from the build's bin/) the source tree's bridge/web/page.
// `searched` gets every candidate, for the error when none holds it ("": none).
std::string web_page_dir(std::vector<std::string>* searched = nullptr);
// Chart.js for the page: $LAUV_HIL_CHART_JS, else Debian's libjs-chart.js
// (/usr/share/javascript/chart.js/chart.min.js).
std::string chart_js_path();

// The folder the running executable is in ("" when /proc/self/exe cannot be read).
std::string executable_dir();

// How the user starts one of tools/' scripts (NAME: "with-vcan", "plot-mission", ...) in a message:
// the source tree's tools/NAME from the build's executables, the installed lauv-hil-NAME otherwise.
std::string tool_command(const std::string& name);
// "apt-get install PACKAGE", and from the build's executables ", or run SOURCE/tools/install-deps".
std::string install_hint(const std::string& debian_package);

}  // namespace lauv::bridge
