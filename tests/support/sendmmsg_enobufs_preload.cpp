// LD_PRELOAD for the ENOBUFS end-to-end test: vcan never refuses a frame (it has no queue
// that fills), so this makes the kernel's "transmit queue full" happen on a CAN socket. The
// calls of sendmmsg() on AF_CAN sockets are numbered from 1; those in the windows of
// LAUV_TEST_SENDMMSG_ENOBUFS ("A-B,C-D": inclusive) fail with ENOBUFS and send nothing, as
// the kernel does when the interface's queue is full. Every other call is the real one.
#include <dlfcn.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace {

using SendMmsg = int (*)(int, mmsghdr*, unsigned int, int);

long call_count = 0;

bool in_a_window(long call) {
  const char* spec = std::getenv("LAUV_TEST_SENDMMSG_ENOBUFS");
  while (spec != nullptr && *spec != '\0') {
    char* end = nullptr;
    const long first = std::strtol(spec, &end, 10);
    if (end == spec || *end != '-') return false;
    spec = end + 1;
    const long last = std::strtol(spec, &end, 10);
    if (end == spec) return false;
    if (call >= first && call <= last) return true;
    spec = *end == ',' ? end + 1 : end;
  }
  return false;
}

}  // namespace

extern "C" int sendmmsg(int fd, mmsghdr* messages, unsigned int count, int flags) {
  static const auto real = reinterpret_cast<SendMmsg>(dlsym(RTLD_NEXT, "sendmmsg"));
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0 && address.ss_family == AF_CAN &&
      in_a_window(++call_count)) {
    errno = ENOBUFS;
    return -1;
  }
  return real(fd, messages, count, flags);
}
