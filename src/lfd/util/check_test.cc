#include "lfd/util/check.h"

#include <gtest/gtest.h>

#include <string>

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
}

// A condition that holds throws nothing and costs nothing: the message's arguments are only
// evaluated when it fails (hot loops check every pixel and ray), and the condition exactly once.
TEST(Require, EvaluatesTheConditionOnceAndTheMessageOnlyOnFailure) {
  int conditions = 0, messages = 0;
  auto holds = [&](bool value) {
    ++conditions;
    return value;
  };
  auto described = [&] {
    ++messages;
    return std::string("described");
  };
  LFD_REQUIRE(holds(true), "never {}", described());
  EXPECT_EQ(conditions, 1);
  EXPECT_EQ(messages, 0) << "the message of a condition that held was formatted";
  try {
    LFD_REQUIRE(holds(false), "field {}", described());
    ADD_FAILURE() << "a false condition did not throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "field described");
  }
  EXPECT_EQ(conditions, 2);
  EXPECT_EQ(messages, 1);
}

}  // namespace
}  // namespace lfd
