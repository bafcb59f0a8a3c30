#include "unix_socket_file.h"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace lauv::bridge {
namespace {

enum class SocketProbe { kNobodyThere, kStale, kLive, kUnknown };

// A non-blocking connect: a live daemon accepts (or has a full backlog), a dead one's
// file refuses. Never waits.
SocketProbe probe_unix_socket(const std::string& path, std::string& detail) {
  if (path.size() > max_unix_socket_path_bytes()) {
    detail = "path too long for a Unix socket";
    return SocketProbe::kUnknown;
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    detail = std::strerror(errno);
    return SocketProbe::kUnknown;
  }
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  const int result = ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  const int error = result == 0 ? 0 : errno;
  ::close(fd);
  if (result == 0 || error == EAGAIN || error == EINPROGRESS) return SocketProbe::kLive;
  if (error == ECONNREFUSED) return SocketProbe::kStale;
  if (error == ENOENT) return SocketProbe::kNobodyThere;
  detail = std::strerror(error);
  return SocketProbe::kUnknown;
}

}  // namespace

std::size_t max_unix_socket_path_bytes() { return sizeof(sockaddr_un::sun_path) - 1; }

std::optional<std::string> clear_stale_unix_socket(const std::string& path) {
  struct stat info {};
  if (::lstat(path.c_str(), &info) != 0) {
    if (errno == ENOENT) return std::nullopt;
    return fmt::format("cannot use the control socket path {}: {}", path, std::strerror(errno));
  }
  if (!S_ISSOCK(info.st_mode))
    return fmt::format("{} exists and is not a socket; not replacing it with the control socket", path);
  std::string detail;
  switch (probe_unix_socket(path, detail)) {
    case SocketProbe::kNobodyThere: return std::nullopt;
    case SocketProbe::kLive:
      return fmt::format("another lauv-hil is already answering on the control socket {}; stop it or use another path",
                         path);
    case SocketProbe::kUnknown:
      return fmt::format("cannot tell whether a daemon still answers on {}: {}", path, detail);
    case SocketProbe::kStale: break;
  }
  if (::unlink(path.c_str()) != 0 && errno != ENOENT)
    return fmt::format("cannot remove the stale control socket {}: {}", path, std::strerror(errno));
  return std::nullopt;
}

std::optional<FileIdentity> identity_of(const std::string& path) {
  struct stat info {};
  if (::lstat(path.c_str(), &info) != 0) return std::nullopt;
  return FileIdentity{info.st_dev, info.st_ino};
}

void remove_if_same_file(const std::string& path, const FileIdentity& expected) {
  if (identity_of(path) == expected) ::unlink(path.c_str());
}

}  // namespace lauv::bridge
