// Helpers shared by all test suites: fresh temporary folders, running the eogs binary, and
// skipping tests whose real data is absent.
#pragma once

#include "test_paths.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace eogs::test {

// A new empty folder under the system temp directory, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs the eogs binary with `args` (no shell: each element is one argv entry).
CommandResult RunEogs(const std::vector<std::string>& args);

// Runs a shell command line, capturing stdout and stderr.
CommandResult RunShell(const std::string& command_line);

// Validates the JSON document at `json_path` against `schemas/<schema_file>` with Debian's
// python3-jsonschema; exit_code 0 when valid, the errors in `err` otherwise.
CommandResult ValidateAgainstSchema(const std::filesystem::path& json_path,
                                    const std::string& schema_file);

// The JAX_068 folder, or an empty path when the shared data is absent.
std::filesystem::path Jax068Dir();

}  // namespace eogs::test

// Skips the current test, saying why, when the JAX_068 data is absent.
#define EOGS_REQUIRE_JAX068()                                                     \
  do {                                                                            \
    if (::eogs::test::Jax068Dir().empty())                                        \
      GTEST_SKIP() << "JAX_068 data not found under " << ::eogs::test::DataDir(); \
  } while (0)
