// A run's folder: every log of one `lauv-hil run` in one place, named by its start time.
// Made exclusively (two runs never share one), private to its user (private_folder.h), and
// marked by run.lock (the daemon's pid) while the run lives: a run.lock whose process is
// gone, with no summary.json, is a crashed run.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

namespace lauv::bridge {

inline constexpr const char* kRunMarkerName = "run.lock";

// A folder or output path the run must not use (another user's folder, a run's logs, a path
// two logs would share): a bad argument, exit status 2.
class RunFolderRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The default (REQUESTED empty): runs/run-YYYYmmddTHHMMSSZ, or -2, -3, ... when a run started
// in the same second took it. REQUESTED: that folder, made when missing; an existing one
// must hold no run's files (run_file_name) unless OVERWRITE, which removes them first (never
// a live run's); those of a start that failed are removed without. Throws RunFolderRefused with the path and the reason.
std::string create_run_folder(const std::string& requested_dir, bool overwrite);

// A world's vehicle folder DIR under its run folder (made by create_run_folder just before).
std::string create_vehicle_folder(const std::string& dir);

// NAME (a file name, no folder) is one the run writes in its folder: can.log, truth.csv,
// serial-broom.log, summary.json, run.lock, ...
bool run_file_name(const std::string& name);

// What a folder says about the run that used it: nothing when it holds none; else a
// sentence for people ("a crashed run: lauv-hil pid 123 is gone and left no summary.json").
struct RunFolderState {
  // kNotStarted: logs without summary.json or run.lock, a start that failed (a bad scenario, a
  // pty that could not be made: the daemon removed its run.lock), replaced without --overwrite.
  enum class Kind { kRunning, kCrashed, kEnded, kNotStarted } kind;
  long pid = 0;  // from run.lock (0: none)
  std::string text;
};
std::optional<RunFolderState> run_folder_state(const std::string& dir);

}  // namespace lauv::bridge
