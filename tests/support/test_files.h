// Files of the tests: a folder of its own per test, files written and read whole.
#pragma once

#include <string>

namespace lauv::test {

// TempDir()/name, emptied (removed and made again): a test's own folder, nothing left from a run before.
std::string fresh_test_dir(const std::string& name);
// The running GoogleTest test's name (for folders named after the test).
std::string current_test_name();
void write_file(const std::string& path, const std::string& text);
std::string read_file(const std::string& path);  // "" when it cannot be read

}  // namespace lauv::test
