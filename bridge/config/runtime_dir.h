// The user's private folder for what a run shares with the on-board side (the pty symlinks):
// $XDG_RUNTIME_DIR/lauv-hil when that is usable, else /tmp/lauv-hil-<uid>. Per user, so that
// another user can neither block nor swap it; lauv-onboard-serial follows the same rule.
#pragma once

#include <string>

namespace lauv::bridge {

// $XDG_RUNTIME_DIR/lauv-hil when XDG_RUNTIME_DIR is an absolute path to a folder of this
// user's that nobody else can write (as the XDG spec promises), else /tmp/lauv-hil-<euid>.
// Only names it: the folder is made (mode 0700) and checked where it is used.
std::string default_runtime_dir();

}  // namespace lauv::bridge
