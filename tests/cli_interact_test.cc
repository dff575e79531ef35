// `lfd interact …` over the real binary (docs/interaction.md).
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

std::filesystem::path LeapData() {
  const char* env = std::getenv("LFD_SHARED_DATA");
  return std::filesystem::path(env ? env : LFD_SHARED_DATA) / "leap";
}

// Every recording of ../shared/data/leap: its frames, duration and hand counts.
TEST_F(Cli, InteractInfoDescribesEveryRecording) {
  const auto root = LeapData();
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no Leap data at " << root;
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(root / "recordings")) {
    const Result r = Run("interact info " + e.path().string() + " --json");
    ASSERT_EQ(r.code, 0) << e.path() << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GT(j["frames"].get<int>(), 50) << e.path();
    EXPECT_GT(j["duration_s"].get<double>(), 0.5) << e.path();
    EXPECT_GE(j["max_hands"].get<int>(), 1) << e.path();
    ++files;
  }
  EXPECT_EQ(files, 13);
  const Result text = Run("interact info " + (root / "recordings" / "three-claps.json").string());
  EXPECT_THAT(text.out, HasSubstr("403 frames"));
  EXPECT_THAT(text.out, HasSubstr("at most 2 hands"));
  const Result bad = Run("interact info " + WriteFile("broken.json", R"({"frames": [{"id": 1}]})"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("broken.json frame 0: timestamp: missing"));
}

// The calibration study: under 1 mm RMS at 20 samples a marker, falling with more samples.
TEST_F(Cli, CalibrationStudyFallsWithSamplesPerMarker) {
  const Result r = Run("interact calibration-study --display desk --trials 5 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = nlohmann::json::parse(r.out)["rows"];
  ASSERT_EQ(rows.size(), 7u);
  for (const auto& row : rows) {
    if (row["samples"].get<int>() >= 20) EXPECT_LT(row["worst_rms_mm"].get<double>(), 1.0) << row.dump();
  }
  EXPECT_GT(rows[0]["mean_rms_mm"].get<double>(), rows[6]["mean_rms_mm"].get<double>());
}

// The gestures' figure (docs/interaction.md "Gestures") and a recording through the recogniser.
TEST_F(Cli, GestureStudyAndRecordingGestures) {
  const Result study = Run("interact gesture-study --seeds 3 --json");
  ASSERT_EQ(study.code, 0) << study.err;
  const auto rows = nlohmann::json::parse(study.out)["rows"];
  ASSERT_EQ(rows.size(), 7u);
  for (const auto& row : rows) {
    EXPECT_GE(row["worst_reported_fraction"].get<double>(), 0.95) << row.dump();
    EXPECT_EQ(row["spurious_switches"].get<int>(), 0) << row.dump();
  }
  const auto file = LeapData() / "recordings" / "rollAndPitchCropped.json";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "no " << file;
  const Result r = Run("interact gestures " + file.string() + " --json --states " + (dir_ / "states.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["modes"]["rotate"].get<int>(), 600) << j.dump();
  for (const char* axis : {"x", "y", "z"}) EXPECT_GT(j["turned_deg"][axis].get<double>(), 60.0) << j.dump();
  int lines = 0;
  std::ifstream states(dir_ / "states.jsonl");
  for (std::string line; std::getline(states, line); ++lines) EXPECT_TRUE(nlohmann::json::parse(line).contains("mode"));
  EXPECT_EQ(lines, j["frames"].get<int>());
  const Result map = Run("interact gestures " + file.string() + " --map");
  ASSERT_EQ(map.code, 0) << map.err;
  EXPECT_THAT(map.out, HasSubstr("pan"));
  const Result bad = Run("interact gestures " + file.string() + " --calibration " + WriteFile("c.json", "{}"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("c.json"));
}

}  // namespace
