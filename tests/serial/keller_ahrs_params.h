// Walks a twin's parameter declaration as the bridge's config loader does.
#pragma once

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace lauv::test {

struct ParamChecker {
  std::set<std::string> keys;
  void number(const char* key, double& value, double min, double max, const char* unit, const char* description) {
    EXPECT_TRUE(keys.insert(key).second) << key;
    EXPECT_LE(min, value) << key;
    EXPECT_LE(value, max) << key;
    EXPECT_NE(unit, nullptr);
    EXPECT_GT(std::string(description).size(), 5u) << key;
  }
  void flag(const char* key, bool&, const char* description) {
    EXPECT_TRUE(keys.insert(key).second) << key;
    EXPECT_GT(std::string(description).size(), 5u) << key;
  }
};

}  // namespace lauv::test
