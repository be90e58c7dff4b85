// Test helper: the synthetic known-answer scene of the integration tests, made by the CLI.
#pragma once

#include "test_support.h"

#include <filesystem>
#include <string>
#include <vector>

namespace eogs::test {

// `eogs synth -o out` of a 96 m square at 0.5 m GSD, `dates` dates, buildings up to 20 m over
// ~0.25 of the square, seed 1, 2 threads; `extra` arguments are appended (e.g. a pointing error).
inline CommandResult MakeKnownAnswerScene(const std::filesystem::path& out,
                                          int dates,
                                          const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"synth",
                                   "-o",
                                   out.string(),
                                   "--size-m",
                                   "96",
                                   "--gsd",
                                   "0.5",
                                   "--views",
                                   std::to_string(dates),
                                   "--max-building-height",
                                   "20",
                                   "--seed",
                                   "1",
                                   "--threads",
                                   "2"};
  args.insert(args.end(), extra.begin(), extra.end());
  return RunEogs(args);
}

}  // namespace eogs::test
