#pragma once
// Helpers for lfd's GoogleTest suites (tests only).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "lfd/util/error.h"

namespace lfd::testing {

// True under CI: the environment variable CI is "true", as CI services set it.
inline bool UnderCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string_view(ci) == "true";
}

// "" when `path` exists; else what is missing, for the skip or failure that follows.
inline std::string MissingTestData(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return "";
  return "no test data at " + path.string() +
         " (../shared/data is not part of the repository; LFD_SHARED_DATA names a copy elsewhere)";
}

}  // namespace lfd::testing

// LFD_REQUIRE_TEST_DATA(path), first in a test that reads data from outside the repository
// (../shared/data): where `path` is missing the test is skipped, so that a checkout without the
// data still passes — but under CI (CI=true) it fails, since there a skip would pass silently
// and hide that the test never ran (as the X-display tests fail on a skip under xvfb-run).
#define LFD_REQUIRE_TEST_DATA(path)                                                                    \
  do {                                                                                                 \
    if (const std::string lfd_missing_ = ::lfd::testing::MissingTestData(path); !lfd_missing_.empty()) { \
      if (::lfd::testing::UnderCi()) FAIL() << lfd_missing_ << "; CI=true, where every test must run";    \
      GTEST_SKIP() << lfd_missing_;                                                                    \
    }                                                                                                  \
  } while (false)

namespace lfd::testing {

// Runs f and returns the message of the InputError it throws; fails the test if it throws none.
template <typename F>
std::string InputErrorMessage(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

// A fixture with a fresh folder per test, removed afterwards.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           (std::string("lfd_") + info->test_suite_name() + "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;
};

}  // namespace lfd::testing
