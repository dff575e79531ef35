#include "lfd/retarget/capture_retarget.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/renderers.h"
#include "lfd/retarget/saliency.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

// towers by linear18 on lfd72's observer line, as lfd scene render-rig writes it.
struct TowersCapture {
  Display display = LoadDisplayPreset("lfd72");
  Scene scene = MakeBuiltinScene("towers");
  Rig rig;
  std::vector<cv::Mat> cameras;
  CaptureRetargetGeometry geometry;
  TowersCapture() {
    rig = PlaceRigOnObserverLine(LoadRigPreset("linear18"), scene, display);
    const RayTracer tracer(scene, Sim3d());
    for (const Camera& c : rig.cameras) cameras.push_back(RenderCamera(tracer, c).colour);
    geometry = MakeCaptureRetargetGeometry(display, rig, scene.roi, scene.behind_screen_fraction,
                                           scene.placement_pitch_deg);
  }
};

const TowersCapture& Towers() {
  static const TowersCapture t;
  return t;
}

TEST(HalfResolutionRig, ProjectsWherePyrDownMovesThePixels) {
  const Rig rig = LoadRigPreset("linear18");
  const Rig half = HalfResolutionRig(rig);
  const Camera& c = rig.cameras[3];
  const Camera& h = half.cameras[3];
  EXPECT_EQ(h.width, 320);
  EXPECT_EQ(h.height, 240);
  const Eigen::Vector3d p = c.Unproject(Eigen::Vector2d(100.5, 200.5), 1.7);  // texel (100, 200)'s centre
  const Eigen::Vector2d q = h.Project(p).value();
  EXPECT_NEAR(q.x(), 50.5, 1e-9);  // texel 50 of the half image is centred on texel 100
  EXPECT_NEAR(q.y(), 100.5, 1e-9);
}

// A capture placed metrically (its explicit display_from_world the screen-filling placement, no
// region of interest): the region to fit is the depth range its cameras see, close to the
// region of interest's own placed range, and the function fits that range into the display's.
TEST(CaptureRetargeter, AnExplicitlyPlacedCaptureFitsTheDepthRangeItsCamerasSee) {
  const TowersCapture& t = Towers();
  const CaptureRetargetGeometry placed =
      MakePlacedCaptureRetargetGeometry(t.display, t.rig, t.geometry.placed_from_world, t.cameras);
  std::printf("region of interest placed: %.0f … %.0f mm; seen by the cameras: %.0f … %.0f mm\n",
              t.geometry.ranges.scene_far, t.geometry.ranges.scene_near, placed.ranges.scene_far,
              placed.ranges.scene_near);
  EXPECT_EQ(placed.placed_from_world.scale, t.geometry.placed_from_world.scale);
  const double depth = t.geometry.ranges.scene_near - t.geometry.ranges.scene_far;
  EXPECT_NEAR(placed.ranges.scene_far, t.geometry.ranges.scene_far, 0.2 * depth);
  EXPECT_NEAR(placed.ranges.scene_near, t.geometry.ranges.scene_near, 0.2 * depth);
  CaptureRetargeter retargeter(placed, DepthSweepOptions());
  const DepthRetarget f = retargeter.Retarget(RetargetMode::kAdaptive, t.cameras, RetargetOptions()).retarget;
  EXPECT_NEAR(f.DisplayZ(placed.ranges.scene_far), -t.display.comfortable_back_mm(), 1.0);
  EXPECT_NEAR(f.DisplayZ(placed.ranges.scene_near), t.display.comfortable_front_mm(), 1.0);
}

// The largest difference in display depth between two functions over the scene's depth range.
double WorstDifference(const DepthRetarget& a, const DepthRetarget& b, const RetargetRanges& ranges) {
  double worst = 0.0;
  for (double z = ranges.scene_far; z <= ranges.scene_near; z += 5.0)
    worst = std::max(worst, std::abs(a.DisplayZ(z) - b.DisplayZ(z)));
  return worst;
}

// Judged against the function from the ray tracer's true depth and colour of the three views:
// the front end's quarter-size views from half-size cameras come at least as close to it as
// the full-resolution sweeps (towers: 88 mm against 140 mm at worst, 2026-12-21).
TEST(CaptureRetargeter, ComesAsCloseToTheTrueDepthsFunctionAsFullResolutionSweeps) {
  const TowersCapture& t = Towers();
  const RetargetOptions options;
  std::vector<SaliencyView> true_views;
  const RayTracer tracer(t.scene, t.geometry.placed_from_world);
  for (int m : SaliencyModules(t.display)) {
    RenderedImage r = RenderModule(tracer, t.display, m);
    r.depth.setTo(std::numeric_limits<float>::infinity(), r.depth != r.depth);  // no ray: no surface
    true_views.push_back({r.colour, r.depth});
  }
  const DepthRetarget truth =
      MakeRetarget(RetargetMode::kAdaptive, t.display, t.geometry.ranges,
                   MeasureSaliency(true_views, t.geometry.ranges.scene_far, t.geometry.ranges.scene_near,
                                   t.display.observer().z(), options.saliency),
                   options)
          .retarget;
  CaptureRetargeter fast(t.geometry, DepthSweepOptions());
  const DepthRetarget quick = fast.Retarget(RetargetMode::kAdaptive, t.cameras, options).retarget;
  const DepthRetarget full =
      RetargetFromCapture(RetargetMode::kAdaptive, t.geometry, t.cameras, DepthSweepOptions(), options).retarget;
  const double quick_error = WorstDifference(quick, truth, t.geometry.ranges);
  const double full_error = WorstDifference(full, truth, t.geometry.ranges);
  std::printf("worst display-depth difference from the true-depth function: quick views %.1f mm, full sweeps %.1f mm; "
              "between the two %.1f mm\n",
              quick_error, full_error, WorstDifference(quick, full, t.geometry.ranges));
  EXPECT_LE(quick_error, full_error + 10.0);
  // The views are a quarter of the module in each direction and nearly all of it has a depth.
  const std::vector<SaliencyView> views = fast.Views(t.cameras);
  ASSERT_EQ(views.size(), 3u);
  EXPECT_EQ(views[1].colour.cols, (t.display.module(0).width() + 3) / 4);
  EXPECT_GT(cv::countNonZero(views[1].depth < std::numeric_limits<float>::infinity()), views[1].depth.total() * 9 / 10);
}

TEST(CaptureRetargeter, RefusesImagesOfTheWrongCountOrSize) {
  const TowersCapture& t = Towers();
  CaptureRetargeter fast(t.geometry, DepthSweepOptions());
  std::vector<cv::Mat> fewer(t.cameras.begin(), t.cameras.end() - 1);
  EXPECT_THROW(fast.Views(fewer), InputError);
  std::vector<cv::Mat> small = t.cameras;
  cv::resize(small[4], small[4], cv::Size(320, 240));
  try {
    fast.Views(small);
    FAIL() << "a 320×240 image was taken for a 640×480 camera";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("320×240"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lfd
