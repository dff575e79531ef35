// `lfd retarget analyze`, `--retarget` on the renders and on conversion, and the study, over
// the real binary (docs/retargeting.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "lfd/util/file_io.h"
#include "tests/cli_fixture.h"

namespace {

using ::testing::HasSubstr;
using lfd::testing::Cli;
using lfd::testing::Result;
using lfd::testing::kTinyDisplay;
using lfd::testing::kTinyRig;

TEST_F(Cli, RetargetAnalyzeListsMonotoneClustersInsideTheBudget) {
  const std::string out = (dir_ / "analysis.json").string();
  const Result r = Run("retarget analyze --display lfd72 --scene default --json --out " + out + " --plots-out " +
                       (dir_ / "plots").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"mode", "scene_depth_range", "display_depth_range", "clusters", "retarget", "histogram"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["mode"], "adaptive");
  ASSERT_GE(j["clusters"].size(), 4u);
  double prev = -1e9;
  for (const auto& c : j["clusters"]) {
    EXPECT_GE(c["display_from"].get<double>(), prev - 1e-9);
    EXPECT_GT(c["display_to"].get<double>(), c["display_from"].get<double>());
    EXPECT_GE(c["display_from"].get<double>(), -500 - 1e-9);
    EXPECT_LE(c["display_to"].get<double>(), 500 + 1e-9);
    prev = c["display_to"].get<double>();
  }
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(out)), j);
  for (const char* f : {"curves.png", "histograms.png"}) EXPECT_TRUE(std::filesystem::exists(dir_ / "plots" / f)) << f;
  // The text form and the other modes.
  for (const char* mode : {"fill", "linear", "log"}) {
    const Result m = Run(std::string("retarget analyze --display lfd72 --scene towers --mode ") + mode);
    ASSERT_EQ(m.code, 0) << m.err;
    EXPECT_THAT(m.out, HasSubstr(std::string(mode) + " retargeting on lfd72"));
  }
}

TEST_F(Cli, RetargetedRendersKeepTheCentralViewAndShareAFunction) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string fn = (dir_ / "fn.json").string();
  ASSERT_EQ(Run("retarget analyze --display " + display + " --scene default --out " + fn).code, 0);
  // The same function, given as a file, for the modules and the views.
  const Result d = Run("scene render-display --scene default --display " + display + " --retarget " + fn + " --out " +
                       (dir_ / "modules").string());
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "modules" / "retarget.json"));
  const auto render = nlohmann::json::parse(std::ifstream(dir_ / "modules" / "render.json"));
  EXPECT_TRUE(render.contains("placed_from_world"));
  EXPECT_EQ(render["retarget"], "retarget.json");
  // Perspective retargeting: the central view is the screen-filling scene's, whatever the depth map.
  const std::string eye = "--eye 0,0,400 --width 160 --height 90";
  ASSERT_EQ(Run("scene render-view --scene default --display " + display + " --retarget " + fn + " " + eye +
                " --out " + (dir_ / "a.png").string()).code, 0);
  ASSERT_EQ(Run("scene render-view --scene default --display " + display + " --retarget fill " + eye + " --out " +
                (dir_ / "f.png").string()).code, 0);
  const Result c = Run("compare " + (dir_ / "f.png").string() + " " + (dir_ / "a.png").string() + " --json");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_GT(nlohmann::json::parse(c.out)["psnr"].get<double>(), 35.0);
  // The blur model through the function.
  EXPECT_EQ(Run("emulate --model blur --scene default --display " + display + " --retarget adaptive " + eye +
                " --out " + (dir_ / "b.png").string()).code, 0);
}

TEST_F(Cli, ConvertRetargetsThroughTheFunctionItMeasures) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  const std::string cap = (dir_ / "cap").string();
  ASSERT_EQ(Run("scene render-rig --scene default --rig " + rig + " --on-observer-line " + display + " --out " + cap).code, 0);
  const Result r = Run("convert --method all-in-focus --display " + display + " --capture " + cap +
                       " --retarget adaptive --out " + (dir_ / "aif").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "aif" / "module_000.png"));
  const auto fn = nlohmann::json::parse(std::ifstream(dir_ / "aif" / "retarget.json"));
  EXPECT_GE(fn["placed_z"].size(), 2u);
  // Plain conversion has no depth to retarget.
  const Result plain = Run("convert --method plain --display " + display + " --capture " + cap +
                           " --retarget linear --out " + (dir_ / "p").string());
  EXPECT_EQ(plain.code, 1);
  EXPECT_THAT(plain.err, HasSubstr("--method all-in-focus"));
}

// A capture placed metrically (capture.json's explicit display_from_world) is retargeted too: the
// region to fit is the depth range its cameras see in that placement.
TEST_F(Cli, AnExplicitlyPlacedCaptureIsRetargeted) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  const std::string cap = (dir_ / "cap").string();
  ASSERT_EQ(Run("scene render-rig --scene default --rig " + rig + " --on-observer-line " + display + " --out " + cap).code, 0);
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir_ / "cap" / "capture.json"));
  // 10 mm a metre, the region of interest's centre (0, 1.6, −6.75) on the screen.
  j["placement"] = {{"display_from_world", {{"scale", 10}, {"rotation_wxyz", {1, 0, 0, 0}}, {"translation", {0, -16, 67.5}}}}};
  std::ofstream(dir_ / "cap" / "capture.json") << j.dump();
  // The region to fit is what the cameras see: the analysis names a scene range, and the
  // conversion goes through a function fitted to it.
  const Result a = Run("retarget analyze --display " + display + " --capture " + cap);
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_THAT(a.out, HasSubstr("mm (placed) into"));
  const Result r = Run("convert --method all-in-focus --display " + display + " --capture " + cap +
                       " --retarget adaptive --out " + (dir_ / "placed").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "placed" / "retarget.json"));
}

TEST_F(Cli, BadRetargetInputIsNamed) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string base = "scene render-view --scene default --display " + display + " --eye 0,0,400 --out " +
                           (dir_ / "v.png").string() + " --retarget ";
  Result r = Run(base + "squash");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--retarget \"squash\""));
  r = Run(base + WriteFile("broken.json", R"({"placed_z": [0, -1], "display_z": [0, 1], "centre": [0, 0, 400]})"));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("broken.json"));
  EXPECT_THAT(r.err, HasSubstr("placed_z[1]"));
  r = Run(base + WriteFile("garbage.json", "{not json"));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("garbage.json"));
  r = Run(base + "adaptive --retarget-options " + WriteFile("opts.json", R"({"clusters": 16, "springs": 3})"));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("springs"));
  r = Run(base + "adaptive --retarget-options " + WriteFile("opts2.json", R"({"clusters": 0})"));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("clusters"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "v.png"));
  EXPECT_EQ(Run("retarget analyze --display " + display).code, 2);  // neither --scene nor --capture
}

TEST_F(Cli, StudyRetargetingWritesItsReport) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  const Result r = Run("study retargeting --display " + display + " --rig " + rig +
                       " --scene default --quick --clusters 8 --out " + (dir_ / "s").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(std::ifstream(dir_ / "s" / "study.json"));
  ASSERT_EQ(j["scenes"].size(), 1u);
  for (const char* mode : {"none", "fill", "linear", "log", "adaptive"}) {
    EXPECT_TRUE(j["scenes"][0]["modes"].contains(mode)) << mode;
  }
  EXPECT_TRUE(j.contains("video"));
  for (const char* f : {"retargeting.md", "default_curves.png", "default_histograms.png", "default_central.jpg"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_ / "s" / f)) << f;
  }
  EXPECT_THAT(lfd::ReadTextFile(dir_ / "s" / "retargeting.md"), HasSubstr("# Depth retargeting"));
}

}  // namespace
