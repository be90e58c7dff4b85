#include "util/check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace eogs {
namespace {

TEST(Check, PassingCheckDoesNotThrow) { EXPECT_NO_THROW(EOGS_CHECK_LT(1, 2) << "never"); }

TEST(Check, FailingCheckNamesFileExpressionAndValues) {
  try {
    const int a = 3, b = 2;
    EOGS_CHECK_LT(a, b) << "context";
    FAIL() << "no throw";
  } catch (const InternalError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("check_test.cc:"));
    EXPECT_THAT(e.what(), testing::HasSubstr("Check failed: a < b (3 vs. 2)"));
    EXPECT_THAT(e.what(), testing::HasSubstr("context"));
  }
}

}  // namespace
}  // namespace eogs
