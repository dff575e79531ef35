#include "lfd/util/check.h"

#include <gtest/gtest.h>

#include "lfd/util/error.h"

namespace lfd {
namespace {

TEST(CheckDeathTest, FailedCheckNamesExpressionAndValues) {
  const int a = 3, b = 4;
  EXPECT_DEATH(LFD_CHECK_EQ(a, b, "replay with seed {}", 17), "a == b.*3 vs 4.*seed 17");
  EXPECT_DEATH(LFD_CHECK(a > b), "internal check failed: a > b");
}

TEST(Require, ThrowsInputErrorWithMessage) {
  try {
    LFD_REQUIRE(1 + 1 == 3, "field {}: expected {}", "x", "three");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "field x: expected three");
  }
  EXPECT_NO_THROW(LFD_REQUIRE(true, "never"));
}

}  // namespace
}  // namespace lfd
