#include "config/runtime_dir.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

#include <fmt/format.h>

namespace lauv::bridge {

std::string default_runtime_dir() {
  const char* xdg = std::getenv("XDG_RUNTIME_DIR");
  struct stat st {};
  // A sudo'ed run keeps the invoking user's XDG_RUNTIME_DIR: not ours, so not used.
  if (xdg != nullptr && xdg[0] == '/' && ::stat(xdg, &st) == 0 && S_ISDIR(st.st_mode) && st.st_uid == ::geteuid() &&
      (st.st_mode & 077) == 0)
    return fmt::format("{}/lauv-hil", xdg);
  return fmt::format("/tmp/lauv-hil-{}", ::geteuid());
}

}  // namespace lauv::bridge
