// The page's files, read into memory when the server starts: a reply never touches the disk
// on the loop's thread, and a file changed under a running daemon does not change its page.
#pragma once

#include <map>
#include <optional>
#include <string>

namespace lauv::bridge {

struct WebFile {
  std::string content_type;
  std::string body;
};

class WebStaticFiles {
 public:
  // index.html, app.js and style.css from page_dir, Chart.js from chart_js (served as
  // /lib/chart.js). Returns what is missing or unreadable, naming the file.
  std::optional<std::string> load(const std::string& page_dir, const std::string& chart_js);
  // "/" is index.html; null for a path that is not one of the files.
  const WebFile* find(const std::string& path) const;

 private:
  std::map<std::string, WebFile> files_;  // by URL path
};

}  // namespace lauv::bridge
