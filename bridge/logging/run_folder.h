// A run's folder: every log of one `lauv-hil run` in one place, named by its start time.
#pragma once

#include <string>

namespace lauv::bridge {

// Creates DIR (given) or runs/run-YYYYmmddTHHMMSSZ (default); throws with the path on failure.
std::string create_run_folder(const std::string& requested_dir);

}  // namespace lauv::bridge
