#include "child_process.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include <fmt/format.h>

namespace lauv::bridge {

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !status_) stop(std::chrono::seconds(2));
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept : pid_(other.pid_), status_(other.status_) { other.pid_ = -1; }

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    if (pid_ > 0 && !status_) stop(std::chrono::seconds(2));
    pid_ = other.pid_;
    status_ = other.status_;
    other.pid_ = -1;
  }
  return *this;
}

std::optional<std::string> ChildProcess::start(const ChildSpec& spec) {
  if (spec.argv.empty()) return std::string("nothing to start (an empty command)");
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) return fmt::format("pipe: {}", std::strerror(errno));
  // Everything the child needs is made before fork: between fork and exec it must not allocate
  // (another thread of the parent may hold the allocator's lock).
  std::vector<char*> argv;
  for (const auto& a : spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::string chdir_what = "chdir " + spec.cwd, open_what = "open " + spec.output_file, exec_what = "exec " + spec.argv[0];
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(report[0]);
    ::close(report[1]);
    return fmt::format("fork: {}", std::strerror(errno));
  }
  if (pid == 0) {
    ::close(report[0]);
    auto fail = [&](const std::string& what) {
      const char* why = std::strerror(errno);
      (void)!::write(report[1], what.data(), what.size());
      (void)!::write(report[1], ": ", 2);
      (void)!::write(report[1], why, std::strlen(why));
      ::_exit(127);
    };
    ::setpgid(0, 0);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::signal(SIGPIPE, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (spec.cpu) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(*spec.cpu, &set);
      if (::sched_setaffinity(0, sizeof(set), &set) != 0) fail("sched_setaffinity");
    }
    if (!spec.cwd.empty() && ::chdir(spec.cwd.c_str()) != 0) fail(chdir_what);
    const int null_in = ::open("/dev/null", O_RDONLY);
    if (null_in >= 0) ::dup2(null_in, 0);
    if (!spec.output_file.empty()) {
      const int out = ::open(spec.output_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (out < 0) fail(open_what);
      ::dup2(out, 1);
      ::dup2(out, 2);
    }
    for (const auto& e : spec.environment) ::putenv(const_cast<char*>(e.c_str()));
    ::execvp(argv[0], argv.data());
    fail(exec_what);
  }
  ::setpgid(pid, pid);  // also here: no race with a signal sent before the child's own call
  ::close(report[1]);
  char buffer[512];
  ssize_t n;
  std::string failure;
  while ((n = ::read(report[0], buffer, sizeof buffer)) != 0) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    failure.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(report[0]);
  pid_ = pid;
  status_.reset();
  if (!failure.empty()) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    status_ = 127;
    return failure;
  }
  return std::nullopt;
}

bool ChildProcess::running() {
  if (pid_ <= 0 || status_) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == 0) return true;
  if (r == pid_) status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  else status_ = -1;  // reaped elsewhere: unknown
  return false;
}

std::optional<int> ChildProcess::exit_status() const { return status_; }

void ChildProcess::signal_group(int signal_number) const {
  if (pid_ > 0 && !status_) ::kill(-pid_, signal_number);
}

bool ChildProcess::wait_for(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (running()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

std::optional<int> ChildProcess::stop(std::chrono::milliseconds grace) {
  if (!running()) return status_;
  signal_group(SIGTERM);
  if (!wait_for(grace)) {
    signal_group(SIGKILL);
    wait_for(std::chrono::seconds(10));
  }
  return status_;
}

}  // namespace lauv::bridge
