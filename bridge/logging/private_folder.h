// Folders a run writes into and others read from (the run folder, the pty folder): made and
// checked so that no other user can swap their files (as ssh refuses a key in a folder
// others can write), and claimed by a pid marker so a crashed run is told from a live one.
#pragma once

#include <optional>
#include <string>

namespace lauv::bridge {

// Why DIR is not safe to write in, with the fix; nothing when it is. Trusted owners: this
// user, root, and under sudo the user who ran it (SUDO_UID). Safe: a folder (or a trusted
// owner's symlink to one) of a trusted owner, writable by nobody else (a group write bit
// is fine for the owner's own private group, as Debian's ssh allows), and every folder above
// it a trusted owner's and writable only by its owner unless sticky (/tmp).
std::optional<std::string> folder_problem(const std::string& dir);

// Makes DIR and the missing folders above it with MODE (umask does not widen it), then
// checks it (folder_problem). Throws std::runtime_error naming DIR. Returns true when DIR
// itself was made (it did not exist).
bool make_private_folders(const std::string& dir, unsigned mode);

// What a marker file (JSON: pid, program, and what the writer adds) says about its writer.
struct MarkerOwner {
  long pid = 0;
  std::string program;  // /proc/PID/comm of the writer: a reused pid is not taken for it
  bool alive = false;   // that process is still there (not a zombie)
};
std::optional<MarkerOwner> read_marker(const std::string& path);

// A marker file holding this process's pid while it lives, created exclusively (O_EXCL: of
// two processes claiming at once one wins; a dead writer's marker is taken over), removed at
// destruction if still ours, unless keep_on_exit (a run that started and did not finish its
// summary keeps it: the next run sees a crashed run, not one that never started). Left
// behind by a crash.
class PidMarker {
 public:
  // Throws std::runtime_error naming PATH when it cannot be written, or when a live
  // process holds it (the message names its pid).
  PidMarker(std::string path, const std::string& run_folder);
  ~PidMarker();
  PidMarker(const PidMarker&) = delete;
  PidMarker& operator=(const PidMarker&) = delete;
  const std::string& path() const { return path_; }
  void keep_on_exit(bool keep) { keep_ = keep; }

 private:
  std::string path_;
  bool keep_ = false;
};

}  // namespace lauv::bridge
