// Behaviour of the eogs binary as a user meets it: help, version, usage errors.
#include "test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace eogs::test {
namespace {

using testing::HasSubstr;
using testing::Not;

TEST(Cli, HelpListsCommandsAndExitsZero) {
  const auto r = RunEogs({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("version"));
}

TEST(Cli, VersionFlagPrintsVersion) {
  const auto r = RunEogs({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("eogs "));
}

TEST(Cli, UnknownCommandIsUsageErrorWithExitTwo) {
  const auto r = RunEogs({"frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("ERROR:"));
  EXPECT_THAT(r.err, Not(HasSubstr("terminate")));
}

TEST(Cli, NoCommandIsUsageError) {
  const auto r = RunEogs({});
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace eogs::test
