// `lfd gl …` over the real binary, with glxgears (mesa-utils) on an X server of its own
// (ctest runs this under xvfb-run: gl/GlxgearsUnderXvfb).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/cli_fixture.h"

namespace {

using ::testing::HasSubstr;
using lfd::testing::Cli;
using lfd::testing::Result;

bool HaveGlxgears() { return std::system("command -v glxgears >/dev/null 2>&1") == 0; }

TEST_F(Cli, GlRunRecordsGlxgearsFrames) {
  if (!std::getenv("DISPLAY") || !HaveGlxgears()) GTEST_SKIP() << "needs an X server (run under xvfb-run) and glxgears";
  const std::string out = (dir_ / "gears").string();
  const Result r = Run("gl run --frames 3 --out " + out + " -- glxgears");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("3 frames of glxgears recorded"));
  std::ifstream in(dir_ / "gears" / "stream.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_EQ(s["frames"], 3);
  EXPECT_EQ(s["display_lists"], 3);                // the three gears, compiled once
  EXPECT_EQ(s["ops"]["glCallList"], 9);            // and drawn in every frame
  EXPECT_EQ(s["ops"]["glFrustum"], 1);             // its projection, from the first reshape
  EXPECT_GT(s["vertices"].get<int>(), 1000);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "gears" / ".lfd-output"));
  const Result info = Run("gl info " + out + "/stream.lfdgl --json");
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["frames"], 3);

  // A stream cut short is refused by name.
  std::ifstream full(dir_ / "gears" / "stream.lfdgl", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(full)), {});
  const std::string cut = WriteFile("cut.lfdgl", bytes.substr(0, bytes.size() - 100));
  const Result bad = Run("gl info " + cut);
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("cut.lfdgl"));
}

TEST_F(Cli, GlRunSaysWhenTheProgramDrawsNothing) {
  const Result early = Run("gl run --frames 3 --out " + (dir_ / "none").string() + " -- true");
  EXPECT_EQ(early.code, 1);
  EXPECT_THAT(early.err, HasSubstr("true exited with code 0 before 3 frames were recorded"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "none"));
  const Result missing = Run("gl run --out " + (dir_ / "none").string() + " -- no-such-program-here");
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("exited with code 127"));
}

// The wrapper never takes the program down: with nowhere to write, glxgears still runs (until
// `timeout` stops it) and says why nothing is recorded.
TEST_F(Cli, TheWrapperNeverCrashesTheProgram) {
  if (!std::getenv("DISPLAY") || !HaveGlxgears()) GTEST_SKIP() << "needs an X server and glxgears";
  const std::string wrapper = (std::filesystem::path(LFD_BINARY).parent_path() / "liblfd_glwrap.so").string();
  const std::string err = (dir_ / "err.txt").string();
  const int status = std::system(("LD_PRELOAD=" + wrapper + " LFD_GL_STREAM=/no/such/folder/s.lfdgl timeout 2 glxgears >/dev/null 2>" + err).c_str());
  EXPECT_EQ(WEXITSTATUS(status), 124);  // stopped by timeout, not by a crash
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_THAT(text, HasSubstr("cannot write /no/such/folder/s.lfdgl.partial"));
}

}  // namespace
