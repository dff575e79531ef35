#include "lfd/util/testing.h"

#include <gmock/gmock.h>
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

namespace lfd {
namespace {

using ::testing::HasSubstr;

// Sets (or, given nullptr, removes) CI for its scope, then puts it back.
class ScopedCi {
 public:
  explicit ScopedCi(const char* value) {
    if (const char* old = std::getenv("CI")) old_ = old;
    if (value) {
      setenv("CI", value, 1);
    } else {
      unsetenv("CI");
    }
  }
  ~ScopedCi() {
    if (old_) {
      setenv("CI", old_->c_str(), 1);
    } else {
      unsetenv("CI");
    }
  }

 private:
  std::optional<std::string> old_;
};

void NeedsMissingData() {
  LFD_REQUIRE_TEST_DATA("/no/such/lfd/test/data");
  ADD_FAILURE() << "went on without its data";
}

void NeedsPresentData() { LFD_REQUIRE_TEST_DATA(std::filesystem::temp_directory_path()); }

// What a helper test reports, kept out of this test's own result.
std::vector<::testing::TestPartResult> Reported(void (*test)()) {
  ::testing::TestPartResultArray results;
  {
    ::testing::ScopedFakeTestPartResultReporter reporter(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
    test();
  }
  std::vector<::testing::TestPartResult> out;
  for (int i = 0; i < results.size(); ++i) out.push_back(results.GetTestPartResult(i));
  return out;
}

// A test whose ../shared/data is missing used to skip and pass silently everywhere: it still
// skips on a checkout without the data, and fails under CI.
TEST(TestData, AMissingDataFolderSkipsButFailsUnderCi) {
  {
    ScopedCi ci("true");
    EXPECT_FATAL_FAILURE(NeedsMissingData(), "no test data at /no/such/lfd/test/data");
    EXPECT_EQ(Reported(NeedsPresentData).size(), 0u) << "present data: nothing to report";
  }
  for (const char* value : {static_cast<const char*>(nullptr), "false", ""}) {
    ScopedCi ci(value);
    const std::vector<::testing::TestPartResult> r = Reported(NeedsMissingData);
    ASSERT_EQ(r.size(), 1u) << (value ? value : "CI unset");
    EXPECT_TRUE(r[0].skipped()) << r[0].message();
    EXPECT_THAT(r[0].message(), HasSubstr("no test data at /no/such/lfd/test/data"));
  }
}

}  // namespace
}  // namespace lfd
