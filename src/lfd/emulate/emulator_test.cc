#include "lfd/emulate/emulator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <limits>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lfd/display/display_geometry.h"
#include "lfd/display/display_json.h"
#include "lfd/emulate/blur_model.h"
#include "lfd/emulate/metrics.h"
#include "lfd/emulate/observer_eyes.h"
#include "lfd/emulate/seen_modules.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/parallel.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

const Display& Lfd72() {
  static const Display d = LoadDisplayPreset("lfd72");
  return d;
}

// Ray-traced lfd72 module images of a built-in scene (cached per scene and mirror setting).
const ModuleImages& Modules(const std::string& scene_name, const Display& display = Lfd72()) {
  static std::map<std::string, ModuleImages> cache;
  const std::string key = scene_name + (display.mirrors() ? "" : "-nomirrors");
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const Scene scene = MakeBuiltinScene(scene_name);
  const RayTracer tracer(scene, DisplayFromWorld(scene, display));
  ModuleImages images;
  images.images.resize(static_cast<size_t>(display.num_modules()));
  for (int m = 0; m < display.num_modules(); ++m) images.images[static_cast<size_t>(m)] = RenderModule(tracer, display, m).colour;
  return cache[key] = std::move(images);
}

RenderedImage PinholeView(const std::string& scene_name, const Eigen::Vector3d& eye) {
  const Scene scene = MakeBuiltinScene(scene_name);
  const RayTracer tracer(scene, DisplayFromWorld(scene, Lfd72()));
  return RenderView(tracer, Lfd72(), eye, Lfd72().equivalent_width(), Lfd72().equivalent_height());
}

cv::Mat Gray(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  g.convertTo(g, CV_64F);
  return g;
}

TEST(Emulator, ScreenSceneMatchesThePinholeViewOnTheObserverLine) {
  const Emulator emulator(Lfd72());
  // Eyes where the whole screen is in view: |x| ≤ V_z·tan(FOV/2) − W/2 ≈ 369 mm on lfd72.
  for (const double x : {0.0, -300.0, 250.0}) {
    const Eigen::Vector3d eye(x, 0, Lfd72().observer().z());
    const EmulatedView view = emulator.Render(Modules("screen"), eye);
    const ImageMetrics m = CompareImages(view.image, PinholeView("screen", eye).colour);
    EXPECT_GE(m.psnr_db, 30.0) << "eye x = " << x;
    EXPECT_GT(m.ssim, 0.9) << "eye x = " << x;
    EXPECT_GT(view.lit_fraction, 0.99);
    RecordProperty("psnr_x" + std::to_string(static_cast<int>(x)), std::to_string(m.psnr_db));
    std::printf("screen scene, eye x = %.0f mm: PSNR %.2f dB, SSIM %.4f\n", x, m.psnr_db, m.ssim);
  }
}

// Median 10–90% rise width (pixels) of the emulated view's horizontal edges inside `mask`,
// at the columns where the pinhole view has a strong step.
double MedianEdgeWidth(const cv::Mat& emulated, const cv::Mat& pinhole, const cv::Mat& mask) {
  const cv::Mat e = Gray(emulated), p = Gray(pinhole);
  std::vector<double> widths;
  constexpr int kHalf = 9;
  for (int y = 0; y < p.rows; y += 2) {
    for (int x = kHalf + 1; x < p.cols - kHalf - 1; ++x) {
      if (!mask.at<uint8_t>(y, x - kHalf) || !mask.at<uint8_t>(y, x + kHalf)) continue;
      const double step = p.at<double>(y, x + 1) - p.at<double>(y, x);
      // A clean edge in the sharp view: a big step with flat sides.
      if (std::abs(step) < 60) continue;
      if (std::abs(p.at<double>(y, x - kHalf) - p.at<double>(y, x)) > 25 ||
          std::abs(p.at<double>(y, x + kHalf) - p.at<double>(y, x + 1)) > 25) continue;
      const double lo = e.at<double>(y, x - kHalf), hi = e.at<double>(y, x + kHalf + 1);
      if (std::abs(hi - lo) < 30) continue;
      auto crossing = [&](double level) {
        for (int k = x - kHalf; k < x + kHalf + 1; ++k) {
          const double a = (e.at<double>(y, k) - lo) / (hi - lo), b = (e.at<double>(y, k + 1) - lo) / (hi - lo);
          if ((a - level) * (b - level) <= 0 && a != b) return k + (level - a) / (b - a);
        }
        return std::nan("");
      };
      const double w = crossing(0.9) - crossing(0.1);
      if (std::isfinite(w)) widths.push_back(std::abs(w));
      x += kHalf;
    }
  }
  if (widths.size() < 20) return std::nan("");
  std::nth_element(widths.begin(), widths.begin() + static_cast<long>(widths.size() / 2), widths.end());
  return widths[widths.size() / 2];
}

TEST(Emulator, LayersBlurGrowsWithDistanceFromTheScreenLikeSz) {
  const Display& d = Lfd72();
  const Eigen::Vector3d eye = d.observer();
  const EmulatedView view = Emulator(d).Render(Modules("layers"), eye);
  const RenderedImage pinhole = PinholeView("layers", eye);
  const Scene scene = MakeBuiltinScene("layers");
  const Sim3d display_from_world = DisplayFromWorld(scene, d);
  const double pixel_mm = d.screen_width_mm() / view.image.cols;
  struct Measured {
    double z, width_px, predicted_px;
  };
  std::vector<Measured> measured;
  for (double world_z : LayersPlaneDepths()) {
    const double z = (display_from_world * Eigen::Vector3d(0, 0, world_z)).z();
    cv::Mat mask = (cv::abs(pinhole.depth - z) < 0.5);
    cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), 2);
    const double width = MedianEdgeWidth(view.image, pinhole.colour, mask);
    // A Gaussian of FWHM s(z) has a 10–90% width of 1.088·FWHM.
    measured.push_back({z, width, 1.088 * d.SpatialResolutionMm(z) / pixel_mm});
    std::printf("plane z = %+7.1f mm: s(z) = %.2f mm, edge width %.2f px (predicted %.2f px)\n", z,
                d.SpatialResolutionMm(z), width, measured.back().predicted_px);
  }
  std::sort(measured.begin(), measured.end(), [](const Measured& a, const Measured& b) { return std::abs(a.z) < std::abs(b.z); });
  for (size_t i = 0; i < measured.size(); ++i) {
    ASSERT_TRUE(std::isfinite(measured[i].width_px)) << "plane z = " << measured[i].z;
    // Within a factor 2 of s(z): the blend of a few discrete module images is a staircase,
    // not a Gaussian, and the edge widths also carry the ~1 px of pixel sampling.
    EXPECT_GT(measured[i].width_px, 0.5 * measured[i].predicted_px) << measured[i].z;
    EXPECT_LT(measured[i].width_px, 2.0 * measured[i].predicted_px) << measured[i].z;
    if (i > 0) {
      EXPECT_GT(measured[i].width_px, measured[i - 1].width_px) << "blur must grow with |z|";
    }
  }
}

// The horizontal shift (pixels) that best maps `a` onto `b` inside `window`: the minimum of the
// sum of squared differences over shifts in ±15 px (0.25 px steps, refined by a parabola).
// (Phase correlation is unreliable here: a blend of two neighbouring views has two peaks.)
double EstimateShiftX(const cv::Mat& a, const cv::Mat& b, const cv::Rect& window) {
  const cv::Rect inner(window.x + 16, window.y, window.width - 32, window.height);
  std::vector<std::pair<double, double>> ssd;
  for (double s = -15; s <= 15; s += 0.25) {
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, s, 0, 1, 0);
    cv::Mat moved;
    cv::warpAffine(a, moved, m, a.size(), cv::INTER_LINEAR);
    ssd.push_back({s, cv::norm(moved(inner), b(inner), cv::NORM_L2SQR)});
  }
  const auto best = std::min_element(ssd.begin(), ssd.end(), [](auto& x, auto& y) { return x.second < y.second; });
  if (best == ssd.begin() || best + 1 == ssd.end()) return best->first;
  const double l = (best - 1)->second, c = best->second, r = (best + 1)->second;
  return best->first + 0.25 * 0.5 * (l - r) / (l - 2 * c + r);
}

TEST(Emulator, ParallaxMatchesGeometry) {
  const Display& d = Lfd72();
  const Emulator emulator(d);
  // The display's parallax comes in views: adjacent modules' rays through a screen point cross
  // the observer line p·V_z/D apart (p the module pitch, D their distance; ~35 mm on lfd72),
  // and between two such positions the screen cross-fades. Two eyes a whole number of views
  // apart see the same blend of modules, so their images differ by the geometric parallax.
  const double pitch = d.module(1).centre().x() - d.module(0).centre().x();
  const double dz = d.observer().z(), step = 2.0 * pitch * dz / -d.module(0).centre().z();
  const Eigen::Vector3d left(-step / 2, 0, dz), right(step / 2, 0, dz);
  const cv::Mat a = Gray(emulator.Render(Modules("layers"), left).image);
  const cv::Mat b = Gray(emulator.Render(Modules("layers"), right).image);
  const RenderedImage pinhole = PinholeView("layers", d.observer());
  const Scene scene = MakeBuiltinScene("layers");
  const Sim3d display_from_world = DisplayFromWorld(scene, d);
  const double pixel_mm = d.screen_width_mm() / a.cols;
  for (double world_z : {0.25, -0.4}) {
    const double z = (display_from_world * Eigen::Vector3d(0, 0, world_z)).z();
    // A window well inside that plane (from the pinhole depth map): around the pixel farthest
    // from any other depth.
    cv::Mat mask = (cv::abs(pinhole.depth - z) < 0.5);
    cv::rectangle(mask, cv::Rect(0, 0, mask.cols, mask.rows), cv::Scalar(0), 1);  // stay inside the image
    cv::Mat distance;
    cv::distanceTransform(mask, distance, cv::DIST_L2, 5);
    double far;
    cv::Point centre;
    cv::minMaxLoc(distance, nullptr, &far, nullptr, &centre);
    const int half = static_cast<int>(std::min(far - 12.0, 64.0));
    ASSERT_GT(half, 20) << z;
    const cv::Rect window(centre.x - half, centre.y - half, 2 * half, 2 * half);
    const cv::Point2d shift(EstimateShiftX(a, b, window), 0.0);

    // The image of a point at depth z moves by Δ·(−z/(V_z − z)) on the screen.
    const double predicted_px = step * (-z / (dz - z)) / pixel_mm;
    std::printf("plane z = %+7.1f mm: shift %.2f px, predicted %.2f px\n", z, shift.x, predicted_px);
    EXPECT_NEAR(shift.x, predicted_px, 1.0) << "plane z = " << z;
    EXPECT_EQ(shift.x > 0, z < 0) << "behind the screen moves with the eye, in front against it";
  }
}

TEST(Emulator, MirroredModulesLightTheScreenEdgeNearTheEdgeOfTheFov) {
  const Display& d = Lfd72();
  const Eigen::Vector3d eye(-300, 0, d.observer().z());
  DisplayDescription spec = d.spec();
  spec.mirrors = false;
  spec.generated.reset();
  const Display no_mirrors(spec);
  auto right_strip_lit = [&](const Display& display) {
    const EmulatedView view = Emulator(display).Render(Modules("screen", display), eye);
    const cv::Mat strip = Gray(view.image)(cv::Rect(view.image.cols - 40, 0, 40, view.image.rows));
    return cv::countNonZero(strip > 5) / static_cast<double>(strip.total());
  };
  EXPECT_GT(right_strip_lit(d), 0.95);
  EXPECT_LT(right_strip_lit(no_mirrors), 0.05);
}

// Rendering only the module columns one eye samples gives that eye the same view, to the bit,
// from a fraction of the rays — at the centre, off to the side (mirrors) and close up.
TEST(Emulator, OnlyTheColumnsAnEyeSeesGiveTheSameView) {
  const Display& d = Lfd72();
  const Scene scene = MakeBuiltinScene("default");
  const RayTracer tracer(scene, DisplayFromWorld(scene, d));
  const Emulator emulator(d);
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0, 0, d.observer().z()), Eigen::Vector3d(-700, 100, d.observer().z()),
                                     Eigen::Vector3d(300, 0, 1200)}) {
    int64_t rays = 0;
    const ModuleImages seen = RenderModulesSeenFrom(tracer, d, emulator, eye, &rays);
    const cv::Mat a = emulator.Render(seen, eye).image;
    const cv::Mat b = emulator.Render(Modules("default"), eye).image;
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << eye.transpose();
    const int64_t all = int64_t{d.num_modules()} * d.module(0).width() * d.module(0).height();
    EXPECT_LT(rays, all * 2 / 5) << eye.transpose();  // ~31%
  }
}

TEST(Emulator, EyeOutsideTheFovGetsADarkImage) {
  const EmulatedView view = Emulator(Lfd72()).Render(Modules("screen"), Eigen::Vector3d(4000, 0, 1000));
  EXPECT_LT(view.lit_fraction, 0.05);
  EXPECT_LT(cv::countNonZero(Gray(view.image) > 0), 0.05 * view.image.total());
}

TEST(Emulator, ViewDoesNotChangeWithEyeHeight) {
  const Emulator emulator(Lfd72());
  const cv::Mat a = emulator.Render(Modules("screen"), Eigen::Vector3d(100, 0, 2500)).image;
  const cv::Mat b = emulator.Render(Modules("screen"), Eigen::Vector3d(100, 400, 2500)).image;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST(Emulator, BadInput) {
  const Emulator emulator(Lfd72());
  EXPECT_THAT(testing::InputErrorMessage([&] { emulator.Render(Modules("screen"), Eigen::Vector3d(0, 0, -1)); }),
              HasSubstr("in front of the screen"));
  ModuleImages wrong = Modules("screen");
  wrong.images[5] = cv::Mat(10, 10, CV_8UC3);
  EXPECT_THAT(testing::InputErrorMessage([&] { emulator.Render(wrong, Eigen::Vector3d(0, 0, 2500)); }),
              HasSubstr("module 5"));
  wrong.images.pop_back();
  EXPECT_THAT(testing::InputErrorMessage([&] { emulator.Render(wrong, Eigen::Vector3d(0, 0, 2500)); }),
              HasSubstr("71 module images"));
  EXPECT_THROW(EmulatorOptions{.width = 10}.Check(), InputError);
  EXPECT_THROW(EmulatorOptions{.kernel_width = -1}.Check(), InputError);
}

// Issue 26 item 5: eyes beyond any float ray (1e20, 1e300, 1e308, NaN) reached Embree through the
// blur model's view and aborted. Every emulator entry point that takes an eye refuses them by
// the eye's rule (CheckEyePosition, as the viewer's ?x=&y=&z=), before any work.
TEST(Emulator, EyesOutOfRangeAreRefusedNamingTheEye) {
  const Display tiny = DisplayFromJson(JsonValue::Parse(R"({"name": "tiny",
    "screen": {"width_mm": 160, "height_mm": 90},
    "modules": {"generate": {"count": 4, "resolution": [32, 18], "fov_deg": 40, "angular_resolution_deg": 2}},
    "observer": {"distance_mm": 400}})", "tiny"));
  const Emulator emulator(tiny);
  ModuleImages black;
  for (int m = 0; m < tiny.num_modules(); ++m) black.images.emplace_back(18, 32, CV_8UC3, cv::Scalar(0, 0, 0));
  const Scene scene = MakeBuiltinScene("screen");
  const RayTracer tracer(scene, DisplayFromWorld(scene, tiny));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(1e20, 0, 2500), Eigen::Vector3d(0, 0, 1e300),
                                     Eigen::Vector3d(1e308, 0, 0), Eigen::Vector3d(nan, 0, 0),
                                     Eigen::Vector3d(0, -100001, 400)}) {
    for (const auto& [what, call] : std::vector<std::pair<std::string, std::function<void()>>>{
             {"Render", [&] { emulator.Render(black, eye); }},
             {"ModuleColumnsSeen", [&] { emulator.ModuleColumnsSeen(eye); }},
             {"RenderModulesSeenFrom", [&] { RenderModulesSeenFrom(tracer, tiny, emulator, eye); }},
             {"the blur model's view", [&] { RenderView(tracer, tiny, eye, emulator.width(), emulator.height()); }}}) {
      EXPECT_THAT(testing::InputErrorMessage(call), HasSubstr("mm: each coordinate must be finite and within ±100000 mm"))
          << what << " from " << eye.transpose();
    }
  }
  EXPECT_THAT(testing::InputErrorMessage([&] { emulator.Render(black, Eigen::Vector3d(0, 0, 1e300)); }),
              HasSubstr("eye position (0, 0, 1e+300) mm"));
  // The range's edge is an eye like any other (all black: the modules are).
  EXPECT_EQ(emulator.Render(black, Eigen::Vector3d(-kMaxEyeCoordinateMm, 0, kMaxEyeCoordinateMm)).image.size(),
            cv::Size(emulator.width(), emulator.height()));
}

// A display whose observer line runs past the eyes' range: the sweep's eyes are refused,
// naming the display and the eye, instead of being traced.
TEST(Emulator, ObserverLineEyesOutOfRangeNameTheDisplay) {
  const Display edge = DisplayFromJson(JsonValue::Parse(R"({"name": "edge",
    "screen": {"width_mm": 160, "height_mm": 90},
    "modules": {"generate": {"count": 4, "resolution": [32, 18], "fov_deg": 40, "angular_resolution_deg": 2}},
    "observer": {"distance_mm": 400, "x_mm": 99950}})", "edge"));
  EXPECT_EQ(ObserverLineEyes(edge, 1).size(), 1u);  // the central observer is in range
  EXPECT_THAT(testing::InputErrorMessage([&] { ObserverLineEyes(edge, 5); }),
              HasSubstr("display \"edge\": eye 4 of 5 along the observer line: eye position ("));
}

class ModuleFolder : public testing::TempDirTest {};

TEST_F(ModuleFolder, LoadChecksFilesSizesAndDisplay) {
  const Display tiny = DisplayFromJson(JsonValue::Parse(R"({"name": "tiny",
    "screen": {"width_mm": 160, "height_mm": 90},
    "modules": {"generate": {"count": 4, "resolution": [32, 18], "fov_deg": 40, "angular_resolution_deg": 2}},
    "observer": {"distance_mm": 400}})", "tiny"));
  WriteDisplayRender(MakeBuiltinScene("screen"), tiny, 0, 4, dir_ / "m");
  EXPECT_EQ(LoadModuleImages(dir_ / "m", tiny).images.size(), 4u);
  // Another display with the same modules but another name.
  DisplayDescription other = tiny.spec();
  other.name = "other";
  other.generated.reset();
  EXPECT_THAT(testing::InputErrorMessage([&] { LoadModuleImages(dir_ / "m", Display(other)); }),
              HasSubstr("made for display \"tiny\""));
  EXPECT_EQ(LoadModuleImages(dir_ / "m", Display(other), /*any_display=*/true).images.size(), 4u);  // asked for
  cv::imwrite((dir_ / "m" / "module_002.png").string(), cv::Mat(5, 5, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_THAT(testing::InputErrorMessage([&] { LoadModuleImages(dir_ / "m", tiny); }), HasSubstr("module_002.png"));
  std::filesystem::remove(dir_ / "m" / "module_003.png");
  std::ofstream(dir_ / "m" / "module_002.png") << "not a png";
  EXPECT_THAT(testing::InputErrorMessage([&] { LoadModuleImages(dir_ / "m", tiny); }), HasSubstr("module_002.png"));
}

TEST(BlurModel, DeeperMeansBlurrier) {
  const Display& d = Lfd72();
  const RenderedImage pinhole = PinholeView("layers", d.observer());
  const cv::Mat blurred = ApplyDepthBlur(pinhole.colour, pinhole.depth, d);
  const Scene scene = MakeBuiltinScene("layers");
  const Sim3d t = DisplayFromWorld(scene, d);
  double previous = 0;
  std::vector<std::pair<double, double>> by_depth;
  for (double world_z : LayersPlaneDepths()) {
    const double z = (t * Eigen::Vector3d(0, 0, world_z)).z();
    cv::Mat mask = (cv::abs(pinhole.depth - z) < 0.5);
    cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), 2);
    by_depth.push_back({std::abs(z), MedianEdgeWidth(blurred, pinhole.colour, mask)});
    std::printf("blur model, plane z = %+7.1f mm: edge width %.2f px\n", z, by_depth.back().second);
  }
  std::sort(by_depth.begin(), by_depth.end());
  for (const auto& [z, width] : by_depth) {
    EXPECT_GT(width, previous) << "|z| = " << z;
    previous = width;
  }
  BlurModelOptions horizontal;
  horizontal.horizontal_only = true;
  EXPECT_EQ(ApplyDepthBlur(pinhole.colour, pinhole.depth, d, horizontal).size(), pinhole.colour.size());
  EXPECT_THROW(ApplyDepthBlur(pinhole.colour, cv::Mat(3, 3, CV_32F), d), InputError);
}

}  // namespace
}  // namespace lfd
