// The control socket's file: is someone answering on it, is it a leftover of a dead
// daemon, and is the file still the one we created (so close() never removes the socket
// of a daemon that started after us).
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>

namespace lauv::bridge {

// Longest path a Unix socket address holds (sun_path without its NUL).
std::size_t max_unix_socket_path_bytes();

// Makes `path` free for a new socket: nothing there is fine, a socket nobody answers on is
// removed. Error message when a live daemon answers there or the path is something else.
std::optional<std::string> clear_stale_unix_socket(const std::string& path);

struct FileIdentity {
  dev_t device = 0;
  ino_t inode = 0;
  bool operator==(const FileIdentity&) const = default;
};

std::optional<FileIdentity> identity_of(const std::string& path);
// Removes `path` only if it is still the file `expected` names.
void remove_if_same_file(const std::string& path, const FileIdentity& expected);

}  // namespace lauv::bridge
