#include "private_folder.h"

#include <pwd.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace lauv::bridge {

namespace {

std::string user_text(uid_t uid) {
  const passwd* pw = ::getpwuid(uid);
  return pw != nullptr ? fmt::format("uid {} ({})", uid, pw->pw_name) : fmt::format("uid {}", uid);
}

std::string mode_text(mode_t mode) { return fmt::format("{:04o}", static_cast<unsigned>(mode & 07777)); }

std::string comm_of(long pid) {
  std::ifstream in(fmt::format("/proc/{}/comm", pid));
  std::string name;
  std::getline(in, name);
  return name;
}

// The process is there and not a zombie (a killed child its parent has not reaped yet).
bool process_alive(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  std::ifstream in(fmt::format("/proc/{}/stat", pid));
  std::string stat_line;
  std::getline(in, stat_line);
  const auto paren = stat_line.rfind(')');
  if (paren == std::string::npos || paren + 2 >= stat_line.size()) return true;  // no /proc: kill() said it is there
  const char state = stat_line[paren + 2];
  return state != 'Z' && state != 'X';
}

}  // namespace

std::optional<std::string> folder_problem(const std::string& dir) {
  namespace fs = std::filesystem;
  const uid_t me = ::geteuid();
  struct stat link {};
  if (::lstat(dir.c_str(), &link) != 0) return fmt::format("{}: {}", dir, std::strerror(errno));
  if (S_ISLNK(link.st_mode) && link.st_uid != me && link.st_uid != 0)
    return fmt::format("{} is a symlink owned by {}, not by you ({}): that user decides where it points; remove it or choose another folder",
                       dir, user_text(link.st_uid), user_text(me));
  std::error_code ec;
  const fs::path real = fs::canonical(dir, ec);
  if (ec) return fmt::format("{}: {}", dir, ec.message());
  struct stat st {};
  if (::stat(real.c_str(), &st) != 0) return fmt::format("{}: {}", dir, std::strerror(errno));
  if (!S_ISDIR(st.st_mode)) return fmt::format("{} is not a folder", dir);
  if (st.st_uid != me)
    return fmt::format("{} is owned by {}, not by you ({}): that user could swap its files; remove it or choose another folder",
                       dir, user_text(st.st_uid), user_text(me));
  if ((st.st_mode & 022) != 0)
    return fmt::format("{} is writable by its group or others (mode {}): they could swap its files; chmod go-w {}", dir,
                       mode_text(st.st_mode), dir);
  // The folders above, from the root down.
  bool below_sticky = false;
  fs::path above;
  for (const auto& part : real.parent_path()) {
    above /= part;
    struct stat a {};
    if (::stat(above.c_str(), &a) != 0) return fmt::format("{}: {}", above.string(), std::strerror(errno));
    if (below_sticky && a.st_uid != me)
      return fmt::format("{} (above {}) is owned by {}, not by you ({}), in a folder everyone can write: that user could "
                         "swap {}; remove it or choose another folder",
                         above.string(), dir, user_text(a.st_uid), user_text(me), dir);
    const bool shared = (a.st_mode & 022) != 0;
    const bool sticky = (a.st_mode & S_ISVTX) != 0;
    if (shared && !sticky)
      return fmt::format("{} (above {}) is writable by its group or others (mode {}) without the sticky bit: they could "
                         "swap {}; chmod go-w {} or choose another folder",
                         above.string(), dir, mode_text(a.st_mode), dir, above.string());
    if (shared && sticky) below_sticky = true;
  }
  return std::nullopt;
}

bool make_private_folders(const std::string& dir, unsigned mode) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw std::runtime_error("an empty folder name");
  bool made = false;
  fs::path so_far;
  for (const auto& part : fs::path(dir).lexically_normal()) {
    so_far /= part;
    if (part.empty() || part == "/") continue;
    if (::mkdir(so_far.c_str(), static_cast<mode_t>(mode)) == 0) {
      // mkdir's mode is narrowed by the umask, never widened: chmod gives exactly MODE.
      ::chmod(so_far.c_str(), static_cast<mode_t>(mode));
      made = true;
      continue;
    }
    if (errno != EEXIST) throw std::runtime_error(fmt::format("cannot create the folder {}: {}", so_far.string(), std::strerror(errno)));
    made = false;
  }
  if (const auto problem = folder_problem(dir)) throw std::runtime_error(*problem);
  return made;
}

std::optional<MarkerOwner> read_marker(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  MarkerOwner owner;
  if (j.is_object() && j.contains("pid") && j["pid"].is_number_integer()) owner.pid = j["pid"].get<long>();
  if (j.is_object() && j.contains("program") && j["program"].is_string()) owner.program = j["program"].get<std::string>();
  owner.alive = process_alive(owner.pid) && (owner.program.empty() || comm_of(owner.pid) == owner.program);
  return owner;
}

PidMarker::PidMarker(std::string path, const std::string& run_folder) : path_(std::move(path)) {
  const nlohmann::json j{{"pid", static_cast<long>(::getpid())}, {"program", comm_of(::getpid())}, {"run_folder", run_folder}};
  std::ofstream out(path_, std::ios::trunc);
  out << j.dump() << "\n";
  out.flush();
  if (!out) throw std::runtime_error(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
}

PidMarker::~PidMarker() { ::unlink(path_.c_str()); }

}  // namespace lauv::bridge
