#include "private_folder.h"

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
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

// This user, root, and the user who ran sudo.
bool trusted_owner(uid_t uid) {
  if (uid == ::geteuid() || uid == 0) return true;
  if (::geteuid() != 0) return false;
  const char* sudo_uid = std::getenv("SUDO_UID");
  return sudo_uid != nullptr && std::to_string(uid) == sudo_uid;
}

// A group of its own: the owner's primary group with nobody else in it (Debian's user private
// groups, whose umask 002 makes every new folder group-writable).
bool owners_private_group(const struct stat& st) {
  const passwd* pw = ::getpwuid(st.st_uid);
  if (pw == nullptr || pw->pw_gid != st.st_gid) return false;
  const group* gr = ::getgrgid(st.st_gid);
  return gr != nullptr && (gr->gr_mem == nullptr || gr->gr_mem[0] == nullptr);
}

bool writable_by_others(const struct stat& st) {
  return (st.st_mode & 002) != 0 || ((st.st_mode & 020) != 0 && !owners_private_group(st));
}

}  // namespace

std::optional<std::string> folder_problem(const std::string& dir) {
  namespace fs = std::filesystem;
  const uid_t me = ::geteuid();
  struct stat link {};
  if (::lstat(dir.c_str(), &link) != 0) return fmt::format("{}: {}", dir, std::strerror(errno));
  if (S_ISLNK(link.st_mode) && !trusted_owner(link.st_uid))
    return fmt::format("{} is a symlink owned by {}, not by you ({}): that user decides where it points; remove it or choose another folder",
                       dir, user_text(link.st_uid), user_text(me));
  std::error_code ec;
  const fs::path real = fs::canonical(dir, ec);
  if (ec) return fmt::format("{}: {}", dir, ec.message());
  struct stat st {};
  if (::stat(real.c_str(), &st) != 0) return fmt::format("{}: {}", dir, std::strerror(errno));
  if (!S_ISDIR(st.st_mode)) return fmt::format("{} is not a folder", dir);
  if (!trusted_owner(st.st_uid))
    return fmt::format("{} is owned by {}, not by you ({}): that user could swap its files; remove it or choose another folder",
                       dir, user_text(st.st_uid), user_text(me));
  if (writable_by_others(st))
    return fmt::format("{} is writable by its group or others (mode {}): they could swap its files; chmod go-w {}", dir,
                       mode_text(st.st_mode), dir);
  // The folders above, from the root down.
  fs::path above;
  for (const auto& part : real.parent_path()) {
    above /= part;
    struct stat a {};
    if (::stat(above.c_str(), &a) != 0) return fmt::format("{}: {}", above.string(), std::strerror(errno));
    if (!trusted_owner(a.st_uid))
      return fmt::format("{} (above {}) is owned by {}, not by you ({}) or root: that user could swap {}; choose another folder",
                         above.string(), dir, user_text(a.st_uid), user_text(me), dir);
    const bool shared = writable_by_others(a);
    const bool sticky = (a.st_mode & S_ISVTX) != 0;
    if (shared && !sticky)
      return fmt::format("{} (above {}) is writable by its group or others (mode {}) without the sticky bit: they could "
                         "swap {}; chmod go-w {} or choose another folder",
                         above.string(), dir, mode_text(a.st_mode), dir, above.string());
  }
  return std::nullopt;
}

namespace {
// Under sudo a folder made for the invoking user's checkout stays theirs (their next run
// without sudo can write in it).
void give_to_sudo_user(const std::string& path) {
  const char* sudo_uid = std::getenv("SUDO_UID");
  const char* sudo_gid = std::getenv("SUDO_GID");
  if (::geteuid() != 0 || sudo_uid == nullptr || sudo_gid == nullptr) return;
  char* end = nullptr;
  const unsigned long uid = std::strtoul(sudo_uid, &end, 10);
  if (end == sudo_uid || *end != '\0') return;
  const unsigned long gid = std::strtoul(sudo_gid, &end, 10);
  if (end == sudo_gid || *end != '\0') return;
  if (::chown(path.c_str(), static_cast<uid_t>(uid), static_cast<gid_t>(gid)) != 0) return;  // then root's: still trusted
}
}  // namespace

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
      give_to_sudo_user(so_far.string());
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
  const std::string text = j.dump() + "\n";
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0) {
      const bool whole = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
      const int write_errno = errno;
      ::close(fd);
      if (!whole) throw std::runtime_error(fmt::format("cannot write {}: {}", path_, std::strerror(write_errno)));
      return;
    }
    if (errno != EEXIST) throw std::runtime_error(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
    const auto owner = read_marker(path_);
    if (owner && owner->alive)
      throw std::runtime_error(fmt::format("{} is held by lauv-hil pid {}, which is running", path_, owner->pid));
    ::unlink(path_.c_str());  // a dead writer's: taken over
  }
  throw std::runtime_error(fmt::format("cannot claim {}: another process keeps creating it", path_));
}

PidMarker::~PidMarker() {
  if (keep_) return;
  const auto owner = read_marker(path_);
  if (owner && owner->pid == static_cast<long>(::getpid())) ::unlink(path_.c_str());  // only if still ours
}

}  // namespace lauv::bridge
