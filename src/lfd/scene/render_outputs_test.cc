#include "lfd/scene/render_outputs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

class RenderOutputs : public testing::TempDirTest {};

Rig SmallRig() {
  LinearRigOptions o;
  o.count = 3;
  o.baseline = 0.4;
  o.width = 64;
  o.height = 48;
  return MakeLinearRig("small", o);
}

Display SmallDisplay() {
  return DisplayFromJson(JsonValue::Parse(R"({"name": "tiny",
    "screen": {"width_mm": 160, "height_mm": 90},
    "modules": {"generate": {"count": 8, "resolution": [64, 36], "fov_deg": 40, "angular_resolution_deg": 2}},
    "observer": {"distance_mm": 400}, "nodes": {"modules_per_node": 2}})", "tiny"));
}

TEST_F(RenderOutputs, RigCaptureFolderHasEveryFrameCameraAndTheRoi) {
  const Scene scene = MakeBuiltinScene("default");
  const Rig rig = PlaceRigInScene(SmallRig(), scene);
  WriteRigCapture(scene, rig, 2, dir_ / "capture");
  const auto capture = JsonValue::Load(dir_ / "capture" / "capture.json");
  EXPECT_EQ(capture.Get("frames").AsInt(), 2);
  const Rig back = LoadRigFile(dir_ / "capture" / "rig.json");
  ASSERT_TRUE(back.roi.has_value());
  EXPECT_LT((back.roi->centre - scene.roi.centre).norm(), 1e-12);
  // The rig's camera centroid sits at the scene's viewpoint.
  EXPECT_LT((back.cameras[1].Centre() - scene.viewpoint).norm(), 1e-9);
  cv::Mat first, second;
  for (int f = 0; f < 2; ++f) {
    for (const Camera& c : rig.cameras) {
      const auto folder = dir_ / "capture" / "frames" / fmt::format("{:06d}", f);
      const cv::Mat colour = ReadImage(folder / (c.name + ".png"), cv::IMREAD_COLOR);
      const cv::Mat depth = ReadImage(folder / (c.name + ".depth.pfm"), cv::IMREAD_UNCHANGED);
      EXPECT_EQ(colour.size(), cv::Size(64, 48));
      ASSERT_EQ(depth.type(), CV_32F);
      // The ground is below the horizon: the bottom row sees it at a finite positive depth.
      EXPECT_GT(depth.at<float>(47, 32), 0.0f);
      EXPECT_TRUE(std::isfinite(depth.at<float>(47, 32)));
      if (c.name == "cam001") (f == 0 ? first : second) = colour;
    }
  }
  EXPECT_GT(cv::norm(first, second, cv::NORM_L1), 0.0) << "objects move between frames";
  // No staging folders are left beside the output.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir_)) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST_F(RenderOutputs, RigOnTheObserverLineStandsWhereTheViewersDo) {
  const Scene scene = MakeBuiltinScene("default");  // placed with a 12° tilt
  const Display display = SmallDisplay();
  const Rig rig = SmallRig();
  const Rig placed = PlaceRigOnObserverLine(rig, scene, display);
  const Sim3d display_from_world = DisplayFromWorld(scene, display);
  const double scale = display.observer().z() / rig.cameras[0].Centre().z();
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const Eigen::Vector3d in_display = display_from_world * placed.cameras[i].Centre();
    EXPECT_NEAR(in_display.z(), display.observer().z(), 1e-6);
    EXPECT_NEAR(in_display.y(), 0.0, 1e-6);
    EXPECT_NEAR(in_display.x(), scale * rig.cameras[i].Centre().x(), 1e-6);
    // A display point is seen where the unplaced camera sees its rig-frame counterpart.
    const Eigen::Vector3d p_display(120.0, -30.0, -50.0);
    const Eigen::Vector2d seen = placed.cameras[i].Project(display_from_world.Inverse() * p_display).value();
    const Eigen::Vector2d expected = rig.cameras[i].Project(p_display / scale).value();
    EXPECT_LT((seen - expected).norm(), 1e-6) << rig.cameras[i].name;
  }
  ASSERT_TRUE(placed.roi.has_value());
}

TEST_F(RenderOutputs, DisplayRenderWritesTheModuleRangeOnly) {
  const Display display = SmallDisplay();
  WriteDisplayRender(MakeBuiltinScene("layers"), display, 2, 4, dir_ / "node1");
  EXPECT_TRUE(std::filesystem::exists(dir_ / "node1" / "module_002.png"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "node1" / "module_003.depth.pfm"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "node1" / "module_001.png"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "node1" / "module_004.png"));
  const auto render = JsonValue::Load(dir_ / "node1" / "render.json");
  EXPECT_EQ(render.Get("modules").At(0).AsInt(), 2);
  EXPECT_THAT(testing::InputErrorMessage([&] {
                WriteDisplayRender(MakeBuiltinScene("layers"), display, 6, 9, dir_ / "bad");
              }),
              HasSubstr("--modules 6:9"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad"));
}

TEST_F(RenderOutputs, ExistingOutputIsReplacedWholeAndFailuresLeaveNothing) {
  const Display display = SmallDisplay();
  std::filesystem::create_directories(dir_ / "out");
  std::ofstream(dir_ / "out" / "stale.txt") << "old";
  // A folder lfd did not write is never replaced...
  EXPECT_THAT(testing::InputErrorMessage([&] { WriteDisplayRender(MakeBuiltinScene("screen"), display, 0, 1, dir_ / "out"); }),
              HasSubstr("lfd did not write"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out" / "stale.txt"));
  // ...one it wrote is, whole, while it holds only what its marker lists...
  std::filesystem::remove(dir_ / "out" / "stale.txt");
  WriteDisplayRender(MakeBuiltinScene("screen"), display, 0, 1, dir_ / "out");
  std::ofstream(dir_ / "out" / "module_000.png") << "changed";
  WriteDisplayRender(MakeBuiltinScene("screen"), display, 0, 1, dir_ / "out");
  EXPECT_TRUE(ReadImage(dir_ / "out" / "module_000.png", cv::IMREAD_COLOR).cols > 0);
  // ...and never when the user put a file of theirs in it (issue 26 item 2).
  std::ofstream(dir_ / "out" / "stale.txt") << "mine";
  EXPECT_THAT(testing::InputErrorMessage([&] { WriteDisplayRender(MakeBuiltinScene("screen"), display, 0, 1, dir_ / "out"); }),
              HasSubstr("stale.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out" / "stale.txt"));
  // A parent that is a file cannot hold the output folder.
  std::ofstream(dir_ / "file") << "x";
  EXPECT_THAT(testing::InputErrorMessage([&] {
                WriteDisplayRender(MakeBuiltinScene("screen"), display, 0, 1, dir_ / "file" / "out");
              }),
              HasSubstr("file/out"));
}

TEST_F(RenderOutputs, EyeViewWritesColourAndDepth) {
  const Display display = SmallDisplay();
  WriteEyeView(MakeBuiltinScene("layers"), display, Eigen::Vector3d(0, 0, 400), 80, 45, dir_ / "v.png",
               dir_ / "v.pfm");
  const cv::Mat depth = ReadImage(dir_ / "v.pfm", cv::IMREAD_UNCHANGED);
  EXPECT_EQ(depth.size(), cv::Size(80, 45));
  EXPECT_THAT(testing::InputErrorMessage([&] {
                WriteEyeView(MakeBuiltinScene("layers"), display, Eigen::Vector3d(0, 0, -5), 8, 8, dir_ / "w.png", "");
              }),
              HasSubstr("in front of the screen"));
}

}  // namespace
}  // namespace lfd
