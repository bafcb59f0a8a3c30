// Where a run writes besides its logs' own names: --pcap and --control must not land on a
// log of the run, and every pty folder is the user's own, claimed while the run lives.
#include <filesystem>
#include <set>

#include <fmt/format.h>

#include "devices/device_registry.h"
#include "hil_runner.h"
#include "logging/run_folder.h"

namespace lauv::bridge {

namespace {
namespace fs = std::filesystem;

constexpr const char* kTtyClaimName = "lauv-hil.pid";
constexpr unsigned kTtyFolderMode = 0700;  // only this user's on-board software opens the ptys

fs::path resolved(const fs::path& p) {
  std::error_code ec;
  const fs::path r = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : r;
}

// FLAG's PATH is refused when it names a file the run writes in one of its folders.
void check_output_path(const std::string& flag, const std::string& path, const std::vector<std::string>& run_folders) {
  const fs::path target = resolved(path);
  const std::string name = target.filename().string();
  if (!run_file_name(name) || (flag == "--control" && name == "control.sock")) return;  // the socket's own place
  for (const auto& folder : run_folders)
    if (resolved(folder) == target.parent_path())
      throw RunFolderRefused(fmt::format("{} {}: the run writes its own {} there; name the file otherwise{}", flag, path, name,
                                         flag == "--pcap" ? fmt::format(" (e.g. {}/can.pcapng)", folder) : ""));
}
}  // namespace

void HilRunner::check_output_paths() const {
  std::vector<std::string> folders{folder_};
  if (is_world())
    for (const auto& v : world_config_.vehicles) folders.push_back(folder_ + "/" + v.name);
  if (!options_.control_socket.empty() && options_.control_socket != "none")
    check_output_path("--control", options_.control_socket, folders);
  if (options_.pcap_path.empty()) return;
  if (!is_world()) {
    check_output_path("--pcap", options_.pcap_path, folders);
  } else {
    for (const auto& v : world_config_.vehicles) check_output_path("--pcap", pcap_path_of(v.name), folders);
  }
  if (!options_.control_socket.empty() && resolved(options_.control_socket) == resolved(options_.pcap_path))
    throw RunFolderRefused(fmt::format("--pcap and --control both name {}", options_.pcap_path));
}

std::string HilRunner::pcap_path_of(const std::string& vehicle) const {
  // --pcap FILE: in a world each vehicle's own capture, FILE with "-<name>" before its extension.
  if (options_.pcap_path.empty() || !is_world()) return options_.pcap_path;
  const fs::path p(options_.pcap_path);
  return (p.parent_path() / (p.stem().string() + "-" + vehicle + p.extension().string())).string();
}

// Each vehicle's serial.tty_dir (the folder of its relative pty paths):
// made 0700 and checked (private_folder.h), refused while another run uses it, cleaned of a
// crashed run's symlinks (they point at /dev/pts/N, which another program may own by now),
// and claimed by lauv-hil.pid.
std::optional<std::string> HilRunner::claim_tty_folders() {
  std::set<std::string> done;
  for (const auto& v : world_config_.vehicles) {
    for (const DeviceEntry* e : wired_devices(v.config)) {
      if (e->bus != DeviceBus::kSerial) continue;
      const SerialDeviceWiring& w = e->serial_wiring(v.config);
      if (w.link != SerialLinkKind::kPty) continue;
      // An absolute path is the user's own place (/dev, $HOME): its link is replaced by the pty
      // link itself, nothing else there is touched or claimed.
      if (fs::path(w.path).is_absolute()) continue;
      const std::string folder = v.config.serial.tty_dir;
      if (!done.insert(resolved(folder).string()).second) continue;
      const std::string key = "serial.tty_dir";
      const std::string who = v.name.empty() ? "" : fmt::format("vehicle {}: ", v.name);
      try {
        make_private_folders(folder, kTtyFolderMode);
      } catch (const std::runtime_error& error) {
        return fmt::format("{}{}: {}", who, key, error.what());
      }
      const std::string claim = (fs::path(folder) / kTtyClaimName).string();
      const auto previous = read_marker(claim);
      if (previous && previous->alive)
        return fmt::format("{}{} {} is in use by lauv-hil pid {}: stop that run, or give this one another {}", who, key, folder,
                           previous->pid, key);
      // A crashed run's symlinks (its claim left behind), or any that points nowhere.
      int removed = 0;
      std::error_code ec;
      for (const auto& entry : fs::directory_iterator(folder, ec)) {
        if (!entry.is_symlink(ec)) continue;
        const fs::path target = fs::read_symlink(entry.path(), ec);
        const bool stale = (previous && target.string().rfind("/dev/pts/", 0) == 0) || !fs::exists(entry.path(), ec);
        if (stale && fs::remove(entry.path(), ec)) ++removed;
      }
      if (removed > 0) {
        const std::string what = fmt::format("removed {} stale pty symlink{} from {}{}", removed, removed == 1 ? "" : "s", folder,
                                             previous ? fmt::format(" (left by lauv-hil pid {}, which is gone)", previous->pid) : "");
        fmt::print(stderr, "lauv-hil: {}{}\n", who, what);
        event_all(0.0, "stale_ptys", what);
      }
      try {
        tty_claims_.push_back(std::make_unique<PidMarker>(claim, folder_));
      } catch (const std::runtime_error& error) {
        return fmt::format("{}{}: {}", who, key, error.what());
      }
    }
  }
  return std::nullopt;
}

}  // namespace lauv::bridge
