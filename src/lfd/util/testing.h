#pragma once
// Helpers for lfd's GoogleTest suites (tests only).

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <string_view>
#include <thread>

#include "lfd/util/error.h"

namespace lfd::testing {

// Polls `done` every `poll_ms` until it holds, for `seconds` at most; true when it held. Tests
// wait this way on what they need — a file, a line in a log, a count — and never for a fixed
// while, which a loaded machine outlasts (a 300 ms wait for a node to join failed under
// `ctest -j2` beside other builds). The deadline is generous: it only bounds how long a broken
// run takes to fail.
template <typename F>
bool WaitUntil(F&& done, double seconds = 60, int poll_ms = 20) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(poll_ms));
  }
  return done();
}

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

// What a loader's `error_of` returns when the text loaded.
inline constexpr const char* kNoError = "(no error)";

// Feeds a loader garbage made from `good`, a valid file's text: 200 copies with 1…max_changes
// random bytes changed, 200 strings of up to 200 random bytes, and every `step`-th truncation.
// `error_of` writes its argument as the file `file_name`, loads it and returns the InputError's
// message (kNoError when it loaded). Every refusal must name the file; every truncation and every
// string of random bytes must be refused, a truncation with its line and column.
inline void ExpectGarbageRefusedNamingTheFile(const std::string& good, const std::string& file_name, size_t step,
                                              int max_changes,
                                              const std::function<std::string(const std::string&)>& error_of) {
  std::mt19937 random(26);
  for (int trial = 0; trial < 200; ++trial) {
    std::string bytes = good;
    for (int k = 0; k <= trial % max_changes; ++k) {
      bytes[std::uniform_int_distribution<size_t>(0, bytes.size() - 1)(random)] = static_cast<char>(random());
    }
    const std::string e = error_of(bytes);
    if (e != kNoError) EXPECT_NE(e.find(file_name), std::string::npos) << "trial " << trial << ": " << e;
    std::string noise(std::uniform_int_distribution<size_t>(0, 200)(random), '\0');
    for (char& c : noise) c = static_cast<char>(random());
    const std::string n = error_of(noise);
    EXPECT_NE(n.find(file_name), std::string::npos) << "trial " << trial << ": " << n;
  }
  for (size_t n = 0; n < good.size(); n += step) {
    const std::string e = error_of(good.substr(0, n));
    EXPECT_NE(e.find(file_name + ":"), std::string::npos) << "cut at " << n << ": " << e;
  }
}

}  // namespace lfd::testing
