#include "web_static_files.h"

#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace lauv::bridge {
namespace {

std::optional<std::string> read_file(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fmt::format("cannot read {}", path);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return fmt::format("cannot read {}", path);
  out = text.str();
  return std::nullopt;
}

}  // namespace

std::optional<std::string> WebStaticFiles::load(const std::string& page_dir, const std::string& chart_js) {
  struct Entry {
    const char* url;
    std::string file;
    const char* type;
  };
  const Entry entries[] = {
      {"/", page_dir + "/index.html", "text/html; charset=utf-8"},
      {"/app.js", page_dir + "/app.js", "text/javascript; charset=utf-8"},
      {"/style.css", page_dir + "/style.css", "text/css; charset=utf-8"},
      {"/lib/chart.js", chart_js, "text/javascript; charset=utf-8"},
  };
  std::map<std::string, WebFile> files;
  for (const Entry& e : entries) {
    WebFile f{e.type, {}};
    if (auto error = read_file(e.file, f.body)) {
      if (std::string(e.url) == "/lib/chart.js")
        return *error + " (Chart.js, from Debian's libjs-chart.js: apt-get install libjs-chart.js; or set LAUV_HIL_CHART_JS)";
      return *error;
    }
    files.emplace(e.url, std::move(f));
  }
  files_ = std::move(files);
  return std::nullopt;
}

const WebFile* WebStaticFiles::find(const std::string& path) const {
  const auto it = files_.find(path == "/index.html" ? "/" : path);
  return it == files_.end() ? nullptr : &it->second;
}

}  // namespace lauv::bridge
