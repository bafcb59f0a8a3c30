#include "run_folder.h"

#include <sys/stat.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "private_folder.h"

namespace lauv::bridge {

namespace {

namespace fs = std::filesystem;

constexpr unsigned kRunFolderMode = 0755;  // others may read the logs, never write them

// The files a run writes at its top (world: world.csv and the vehicles' folders too).
constexpr std::array<const char*, 11> kRunFiles = {"can.log",      "truth.csv",   "events.jsonl", "faults.log",
                                                   "summary.json", "timing.json", "timing.csv",   "control.sock",
                                                   "world.csv",    "world-events.jsonl", kRunMarkerName};

bool has_run_files(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    // The user's own link (truth.csv -> a FIFO, /dev/full) is not a file a run made.
    if (entry.is_symlink(ec)) continue;
    if (run_file_name(entry.path().filename().string())) return true;
    // A world's vehicle folder.
    if (entry.is_directory(ec) && !entry.is_symlink(ec) && fs::exists(entry.path() / "truth.csv", ec)) return true;
  }
  return false;
}

// --overwrite: the old run's files go (a vehicle folder's too), nothing else in DIR.
void remove_run_files(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_symlink(ec)) continue;  // the user's, not the run's
    if (entry.is_directory(ec)) {
      if (fs::exists(entry.path() / "truth.csv", ec)) remove_run_files(entry.path());
      continue;
    }
    if (run_file_name(name) && !fs::remove(entry.path(), ec))
      throw std::runtime_error(fmt::format("--overwrite: cannot remove {}: {}", entry.path().string(), ec.message()));
  }
}

std::string default_run_name() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  return fmt::format("runs/run-{}", stamp);
}

}  // namespace

bool run_file_name(const std::string& name) {
  // A rotated log (--log-max-mb): can.log.1, serial-gps.log.3, ...
  const auto dot = name.find_last_of('.');
  if (dot != std::string::npos && dot + 1 < name.size() &&
      name.find_first_not_of("0123456789", dot + 1) == std::string::npos)
    return run_file_name(name.substr(0, dot));
  for (const char* f : kRunFiles)
    if (name == f) return true;
  // serial-<device>.log and serial-<device>.decoded.log
  return name.rfind("serial-", 0) == 0 && name.size() > 11 && name.compare(name.size() - 4, 4, ".log") == 0;
}

std::optional<RunFolderState> run_folder_state(const std::string& dir) {
  std::error_code ec;
  const bool summary = fs::exists(fs::path(dir) / "summary.json", ec);
  if (const auto owner = read_marker((fs::path(dir) / kRunMarkerName).string())) {
    if (owner->alive)
      return RunFolderState{RunFolderState::Kind::kRunning, owner->pid,
                            fmt::format("a live run: lauv-hil pid {} is writing it", owner->pid)};
    return RunFolderState{RunFolderState::Kind::kCrashed, owner->pid,
                          fmt::format("a crashed run: lauv-hil pid {} is gone and left {}", owner->pid,
                                      summary ? "its run.lock" : "no summary.json")};
  }
  if (summary) return RunFolderState{RunFolderState::Kind::kEnded, 0, "an ended run (summary.json)"};
  if (fs::is_directory(dir, ec) && has_run_files(dir))
    return RunFolderState{RunFolderState::Kind::kNotStarted, 0, "the logs of a run that did not start (no summary.json, no run.lock)"};
  return std::nullopt;
}

std::string create_run_folder(const std::string& requested_dir, bool overwrite) {
  if (requested_dir.empty()) {
    const std::string base = default_run_name();
    try {
      make_private_folders(fs::path(base).parent_path().string(), kRunFolderMode);
    } catch (const std::runtime_error& e) {
      throw RunFolderRefused(fmt::format("run folder: {}", e.what()));
    }
    // mkdir of the last part is the claim: a run started in the same second gets -2, -3, ...
    for (int n = 1; n <= 1000; ++n) {
      const std::string dir = n == 1 ? base : fmt::format("{}-{}", base, n);
      if (::mkdir(dir.c_str(), kRunFolderMode) == 0) {
        ::chmod(dir.c_str(), kRunFolderMode);
        if (const auto problem = folder_problem(dir)) throw RunFolderRefused("run folder: " + *problem);
        return dir;
      }
      if (errno != EEXIST) throw std::runtime_error(fmt::format("cannot create the run folder {}: {}", dir, std::strerror(errno)));
    }
    throw std::runtime_error(fmt::format("cannot create a run folder: {} and 999 more of that second are taken", base));
  }
  bool made = false;
  try {
    made = make_private_folders(requested_dir, kRunFolderMode);
  } catch (const std::runtime_error& e) {
    throw RunFolderRefused(fmt::format("--log-dir: {}", e.what()));
  }
  if (made) return requested_dir;
  if (const auto state = run_folder_state(requested_dir)) {
    if (state->kind == RunFolderState::Kind::kRunning)
      throw RunFolderRefused(fmt::format("--log-dir {} holds {}: choose another folder", requested_dir, state->text));
    if (!overwrite && state->kind != RunFolderState::Kind::kNotStarted)
      throw RunFolderRefused(fmt::format("--log-dir {} holds {}; --overwrite replaces its logs, or choose another folder",
                                           requested_dir, state->text));
    remove_run_files(requested_dir);
  }
  return requested_dir;
}

std::string create_vehicle_folder(const std::string& dir) {
  if (::mkdir(dir.c_str(), kRunFolderMode) == 0)
    ::chmod(dir.c_str(), kRunFolderMode);
  else if (errno != EEXIST)  // (--overwrite of a world's run)
    throw std::runtime_error(fmt::format("cannot create the vehicle folder {}: {}", dir, std::strerror(errno)));
  if (const auto problem = folder_problem(dir)) throw RunFolderRefused("vehicle folder: " + *problem);
  return dir;
}

}  // namespace lauv::bridge
