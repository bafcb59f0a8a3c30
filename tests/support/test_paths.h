// Where the tests find the project's files and the built binaries (set by CMake).
#pragma once

#include <string>

namespace lauv::test {

inline std::string source_path(const std::string& relative) { return std::string(LAUV_SOURCE_DIR) + "/" + relative; }
inline std::string binary_path(const std::string& name) { return std::string(LAUV_BINARY_DIR) + "/bin/" + name; }

}  // namespace lauv::test
