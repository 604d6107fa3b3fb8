#pragma once
// Helpers shared by the tests: where the real data is, scratch folders, message matching.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace navspace::test {

/// ../shared/data beside the checkout (or $NAVSPACE_SHARED_DATA). Empty if absent.
inline std::string SharedDataDir() {
  if (const char* env = std::getenv("NAVSPACE_SHARED_DATA")) return env;
  const std::string dir = NAVSPACE_SHARED_DATA_DIR;
  return std::filesystem::is_directory(dir) ? dir : std::string();
}

/// A fresh, empty scratch folder for one test.
inline std::string ScratchDir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(NAVSPACE_TEST_TMP_DIR) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

inline std::string WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

}  // namespace navspace::test

/// Skips the test with a clear message where ../shared/data is absent.
#define NAVSPACE_REQUIRE_SHARED_DATA(var)                                                   \
  const std::string var = ::navspace::test::SharedDataDir();                                \
  if (var.empty()) {                                                                        \
    GTEST_SKIP() << "real data folder ../shared/data not found (set NAVSPACE_SHARED_DATA)"; \
  }

/// Expects `statement` to throw `type` with what() matching the ECMAScript regex `pattern`.
#define NAVSPACE_EXPECT_THROW_MESSAGE(statement, type, pattern)                   \
  do {                                                                            \
    try {                                                                         \
      statement;                                                                  \
      ADD_FAILURE() << "expected " #type " matching '" << (pattern) << "'";       \
    } catch (const type& e) {                                                     \
      EXPECT_TRUE(std::regex_search(std::string(e.what()), std::regex(pattern)))  \
          << "message '" << e.what() << "' does not match '" << (pattern) << "'"; \
    }                                                                             \
  } while (0)
