#include "lfd/calibrate/display_calibration.h"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "lfd/calibrate/calibration_patterns.h"
#include "lfd/calibrate/photo_simulation.h"
#include "lfd/display/display_json.h"
#include "lfd/display/display_perturbation.h"
#include "lfd/util/error.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

Display Truth(uint32_t seed) {
  PerturbationOptions o;
  o.seed = seed;
  const nlohmann::json j = PerturbedDisplayJson(LoadDisplayJson("lfd72"), LoadDisplayPreset("lfd72"), o);
  return DisplayFromJson(JsonValue::Parse(j.dump(), "true.json"));
}

// The RMS distance, in module pixels, between where two modules put the light that reaches
// the screen points both light directly.
double HitPointRms(const ModuleProjection& a, const ModuleProjection& b, const Display& d) {
  double sum = 0;
  int n = 0;
  for (double y = -d.screen_height_mm() / 2 + 10; y < d.screen_height_mm() / 2; y += 20) {
    for (double x = -d.screen_width_mm() / 2 + 10; x < d.screen_width_mm() / 2; x += 20) {
      const auto pa = a.Project(Eigen::Vector3d(x, y, 0)), pb = b.Project(Eigen::Vector3d(x, y, 0));
      if (!pa || !pb || !a.InViewport(*pa) || !b.InViewport(*pb)) continue;
      sum += (*pa - *pb).squaredNorm();
      ++n;
    }
  }
  return std::sqrt(sum / n);
}

// Exact correspondences from the true module: the fit recovers its screen hit points.
TEST(ModuleFit, RecoversATrueModuleFromExactCorrespondences) {
  const Display design = LoadDisplayPreset("lfd72"), truth = Truth(3);
  for (const int m : {10, 36}) {
    const ModuleProjection& t = truth.module(m);
    std::vector<Eigen::Vector2d> screen, pixels;
    for (int v = 60; v <= 540; v += 40) {
      for (int u = 60; u <= 740; u += 40) {
        const Eigen::Vector3d d = t.DirectionOfPixel(Eigen::Vector2d(u, v));
        const double s = -t.centre().z() / d.z();
        screen.emplace_back(t.centre().x() + s * d.x(), t.centre().y() + s * d.y());
        pixels.emplace_back(u, v);
      }
    }
    const ModuleCalibration c = FitModule(design, m, screen, pixels, CalibrationOptions{});
    ASSERT_TRUE(c.calibrated) << c.why;
    EXPECT_EQ(c.outliers, 0);
    EXPECT_LT(c.rms_px, 0.05);
    EXPECT_GT(c.rms_projection_px, c.rms_px);  // the warp took the lens distortion
    const ModuleProjection fitted = ModuleProjection::FromMatrix(c.projection, 800, 600, c.warp, "fitted");
    EXPECT_LT(HitPointRms(fitted, t, truth), 0.1) << "module " << m;
    EXPECT_GT(HitPointRms(design.module(m), t, truth), 3.0) << "module " << m;
  }
}

// A wrong correspondence among good ones is dropped.
TEST(ModuleFit, DropsOutlierCorners) {
  const Display design = LoadDisplayPreset("lfd72");
  const ModuleProjection& d = design.module(30);
  std::vector<Eigen::Vector2d> screen, pixels;
  for (int v = 100; v <= 500; v += 50) {
    for (int u = 100; u <= 700; u += 50) {
      const Eigen::Vector3d dir = d.DirectionOfPixel(Eigen::Vector2d(u, v));
      const double s = -d.centre().z() / dir.z();
      screen.emplace_back(d.centre().x() + s * dir.x(), d.centre().y() + s * dir.y());
      pixels.emplace_back(u, v);
    }
  }
  pixels[7] += Eigen::Vector2d(25, -10);
  const ModuleCalibration c = FitModule(design, 30, screen, pixels, CalibrationOptions{});
  ASSERT_TRUE(c.calibrated) << c.why;
  EXPECT_EQ(c.outliers, 1);
  EXPECT_LT(c.rms_px, 0.01);
}

// Photographs simulated through the true geometry, calibrated back: the outer modules (whose
// light a side mirror returns) and a central one.
class DisplayCalibration : public testing::TempDirTest {};

TEST_F(DisplayCalibration, SimulatedPhotosCalibrateToAQuarterPixel) {
  const Display design = LoadDisplayPreset("lfd72"), truth = Truth(5);
  const Camera camera = DefaultCalibrationCamera(design);
  const std::filesystem::path& dir = dir_;  // the fixture's own folder, removed by it
  PhotoManifest manifest;
  manifest.design = "lfd72";
  manifest.camera = "camera.json";
  const std::vector<int> modules = {0, 36, 71};
  for (const int m : modules) {
    const CheckerboardLayout board = CheckerboardFor(design, m, PatternOptions{});
    ASSERT_GE(board.squares_x, 4) << "module " << m;
    const std::string board_file = "module_" + std::to_string(m) + "_checkerboard.png", mirror_file = "module_" + std::to_string(m) + "_mirror.png";
    cv::imwrite((dir / board_file).string(), SimulatePhoto(truth, camera, m, CheckerboardImage(board, 800, 600), PhotoOptions{}));
    cv::imwrite((dir / mirror_file).string(), SimulatePhoto(truth, camera, m, MirrorPatternImage(800, 600), PhotoOptions{}));
    manifest.photos.push_back({m, "checkerboard", board_file, board});
    manifest.photos.push_back({m, "mirror", mirror_file, {}});
  }
  const DisplayCalibrationResult r = CalibrateDisplay(design, camera, manifest, dir, CalibrationOptions{});
  for (const int m : modules) {
    const ModuleCalibration& c = r.modules[static_cast<size_t>(m)];
    ASSERT_TRUE(c.calibrated) << c.why;
    const ModuleProjection fitted = ModuleProjection::FromMatrix(c.projection, 800, 600, c.warp, "fitted");
    const double error = HitPointRms(fitted, truth.module(m), truth);
    EXPECT_LT(error, 0.25) << "module " << m << ": " << c.corners << " corners, residual " << c.rms_px;
    std::printf("module %d: %d corners, %d outliers, residual %.3f px (projection alone %.3f), hit points %.3f px (design %.2f px)\n", m,
                c.corners, c.outliers, c.rms_px, c.rms_projection_px, error, HitPointRms(design.module(m), truth.module(m), truth));
  }
  // The side mirrors return the outer modules' light, not the central one's.
  EXPECT_TRUE(r.modules[0].mirrored_left);
  EXPECT_FALSE(r.modules[0].mirrored_right);
  EXPECT_TRUE(r.modules[71].mirrored_right);
  EXPECT_FALSE(r.modules[71].mirrored_left);
  EXPECT_FALSE(r.modules[36].mirrored_left || r.modules[36].mirrored_right);
  // Modules without photographs fall back to the design, named.
  EXPECT_FALSE(r.modules[1].calibrated);
  EXPECT_THAT(r.modules[1].why, HasSubstr("module 1: no checkerboard photograph"));
  const nlohmann::json j = r.DisplayJson(LoadDisplayJson("lfd72"), design);
  EXPECT_EQ(j["calibration"]["fallback_modules"].size(), 69u);
  const Display calibrated = DisplayFromJson(JsonValue::Parse(j.dump(), "calibrated.json"));
  EXPECT_EQ(calibrated.num_modules(), 72);
  // A photograph that shows no board: that module falls back, the rest are calibrated.
  cv::imwrite((dir / "module_36_checkerboard.png").string(), cv::Mat(1080, 1920, CV_8UC1, cv::Scalar(10)));
  const DisplayCalibrationResult broken = CalibrateDisplay(design, camera, manifest, dir, CalibrationOptions{});
  EXPECT_FALSE(broken.modules[36].calibrated);
  EXPECT_THAT(broken.modules[36].why, HasSubstr("module_36_checkerboard.png: the 12×8-corner checkerboard was not found"));
  EXPECT_TRUE(broken.modules[0].calibrated);
  std::filesystem::remove(dir / "module_71_checkerboard.png");
  const DisplayCalibrationResult missing = CalibrateDisplay(design, camera, manifest, dir, CalibrationOptions{});
  EXPECT_FALSE(missing.modules[71].calibrated);
  EXPECT_THAT(missing.modules[71].why, HasSubstr("module_71_checkerboard.png"));
}

TEST(PhotoManifest, RefusesWhatItCannotRead) {
  const auto parse = [](const std::string& text) {
    return testing::InputErrorMessage([&] { PhotoManifest::FromJson(JsonValue::Parse(text, "photos.json")); });
  };
  EXPECT_THAT(parse(R"({"format": "lfd-calibration-photos", "version": 2, "design": "lfd72", "camera": "c.json", "photos": []})"),
              HasSubstr("version 2"));
  EXPECT_THAT(parse(R"({"format": "lfd-calibration-photos", "version": 1, "design": "lfd72", "camera": "c.json",
                        "photos": [{"module": 0, "pattern": "stripes", "file": "a.png"}]})"),
              HasSubstr("photos[0].pattern"));
  EXPECT_THAT(parse(R"({"format": "lfd-calibration-photos", "version": 1, "design": "lfd72", "camera": "c.json",
                        "photos": [{"module": 0, "pattern": "mirror", "file": "../a.png"}]})"),
              HasSubstr("a file name in the folder"));
}

}  // namespace
}  // namespace lfd
