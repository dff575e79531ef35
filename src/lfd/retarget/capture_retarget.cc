#include "lfd/retarget/capture_retarget.h"

#include <opencv2/imgproc.hpp>

#include "lfd/display/placement.h"
#include "lfd/util/error.h"
#include "lfd/retarget/saliency.h"

namespace lfd {

CaptureRetargetGeometry MakeCaptureRetargetGeometry(const Display& display, const Rig& rig,
                                                    const RegionOfInterest& roi, double behind_screen_fraction,
                                                    double pitch_deg) {
  CaptureRetargetGeometry g;
  g.display = &display;
  g.rig = &rig;
  g.placed_from_world = PlacedFromWorld(roi, display, behind_screen_fraction, pitch_deg);
  const auto [far, near] = RoiDepthRange(roi, g.placed_from_world);
  g.ranges = MakeRetargetRanges(display, far, near);
  return g;
}

CaptureRetargetGeometry MakePlacedCaptureRetargetGeometry(const Display& display, const Rig& rig,
                                                          const Sim3d& display_from_world,
                                                          const std::vector<cv::Mat>& first_frame) {
  CaptureRetargetGeometry g;
  g.display = &display;
  g.rig = &rig;
  g.placed_from_world = display_from_world;
  double far = -display.comfortable_back_mm(), near = display.comfortable_front_mm();
  CameraPyramids pyramids;
  const DepthSweepOptions sweep;
  pyramids.Build(rig, first_frame, sweep);
  const ConversionGeometry placed{&display, &rig, display_from_world};
  // All of what the cameras match, with 2% trimmed at either end: the region to fit is the
  // scene's, even where little of it lies beyond the comfortable range.
  SceneDepthRangeOptions o;
  o.min_share = 0.0;
  o.tail = 0.02;
  if (const auto range = EstimateSceneDepthRange(placed, pyramids, far, near, o); range && range->depth_min < range->depth_max) {
    far = range->depth_min;
    near = range->depth_max;
  }
  g.ranges = MakeRetargetRanges(display, far, near);
  return g;
}

std::vector<SaliencyView> CaptureSaliencyViews(const CaptureRetargetGeometry& g, const std::vector<cv::Mat>& cameras,
                                               const DepthSweepOptions& sweep) {
  AllInFocusOptions o;
  o.sweep = sweep;
  o.depth_min_mm = g.ranges.scene_far;
  o.depth_max_mm = g.ranges.scene_near;
  const ConversionGeometry cg{g.display, g.rig, g.placed_from_world};
  const auto modules = SaliencyModules(*g.display);
  AllInFocusConverter converter(cg, modules.front(), modules.back() + 1, o, AllInFocusConverter::Plans::kPerCall);
  converter.Prepare(cameras);
  std::vector<SaliencyView> views;
  for (int m : modules) {
    DepthSweepResult r;
    converter.Convert(m, &r);
    views.push_back({r.colour.clone(), r.depth.clone()});
  }
  return views;
}

Rig HalfResolutionRig(const Rig& rig) {
  Rig half = rig;
  // Continuous pixel coordinates (texel i spans [i, i + 1)): x_half = x / 2 + 1/4.
  Eigen::Matrix3d s;
  s << 0.5, 0, 0.25, 0, 0.5, 0.25, 0, 0, 1;
  for (Camera& c : half.cameras) {
    LFD_REQUIRE(!c.HasDistortion(), "half-resolution rig: camera {} has lens distortion; undistort it first", c.name);
    c.width = (c.width + 1) / 2;
    c.height = (c.height + 1) / 2;
    c.K = s * c.K;
  }
  return half;
}

CaptureRetargeter::CaptureRetargeter(const CaptureRetargetGeometry& g, const DepthSweepOptions& sweep, int view_step)
    : geometry_(g), half_rig_(HalfResolutionRig(*g.rig)), sweep_(sweep),
      mapping_(std::make_unique<DisplayDepthToScene>(g.placed_from_world.Inverse())) {
  LFD_REQUIRE(view_step >= 1 && view_step <= 16, "retargeting: view step {} pixels, expected 1 to 16", view_step);
  // The views have a quarter of the module's side and the cameras half theirs: one level fewer
  // keeps the coarsest level's camera footprint (its side halves: 100×75 → 50×38 at step 4).
  sweep_.levels = std::max(1, sweep.levels - 1);
  sweep_.planes = std::max(sweep.planes / 2, 2 << (sweep_.levels - 1));
  sweep_.finest_level = std::min(sweep.finest_level, sweep_.levels - 1);
  // The saliency histogram needs each view's depth to about a cluster's width, not a plane
  // step: where the coarse level agrees, its depth interpolated will do (24 → 19 ms a frame).
  sweep_.smooth_interpolation = true;
  for (int m : SaliencyModules(*g.display)) {
    rays_.push_back(std::make_unique<ModuleRays>(*g.display, m, view_step));
    sweep_.CheckFor(rays_.back()->width(), rays_.back()->height());
    plans_.push_back(std::make_unique<DepthSweepPlan>(*rays_.back(), *mapping_, half_rig_, g.ranges.scene_far,
                                                      g.ranges.scene_near, sweep_));
  }
}

std::vector<SaliencyView> CaptureRetargeter::Views(const std::vector<cv::Mat>& cameras) {
  LFD_REQUIRE(cameras.size() == geometry_.rig->cameras.size(), "retargeting: {} camera images for the {} cameras of rig {}",
              cameras.size(), geometry_.rig->cameras.size(), geometry_.rig->name);
  half_.resize(cameras.size());
  for (size_t i = 0; i < cameras.size(); ++i) {
    const Camera& c = geometry_.rig->cameras[i];
    LFD_REQUIRE(cameras[i].type() == CV_8UC3 && cameras[i].cols == c.width && cameras[i].rows == c.height,
                "retargeting: camera {}'s image is {}×{} (type {}), expected 8-bit BGR {}×{}", c.name, cameras[i].cols,
                cameras[i].rows, cameras[i].type(), c.width, c.height);
    cv::pyrDown(cameras[i], half_[i]);
  }
  pyramids_.Build(half_rig_, half_, sweep_);
  std::vector<SaliencyView> views;
  for (const auto& plan : plans_) {
    DepthSweepResult r;
    plan->Sweep(pyramids_, &r);
    views.push_back({r.colour, r.depth});
  }
  return views;
}

RetargetResult CaptureRetargeter::Retarget(RetargetMode mode, const std::vector<cv::Mat>& cameras,
                                           const RetargetOptions& options) {
  std::optional<DepthSaliency> saliency;
  if (mode == RetargetMode::kAdaptive) {
    saliency = MeasureSaliency(Views(cameras), geometry_.ranges.scene_far, geometry_.ranges.scene_near,
                               geometry_.display->observer().z(), options.saliency);
  }
  return MakeRetarget(mode, *geometry_.display, geometry_.ranges, saliency, options);
}

RetargetResult RetargetFromCapture(RetargetMode mode, const CaptureRetargetGeometry& g,
                                   const std::vector<cv::Mat>& cameras, const DepthSweepOptions& sweep,
                                   const RetargetOptions& options) {
  std::optional<DepthSaliency> saliency;
  if (mode == RetargetMode::kAdaptive) {
    saliency = MeasureSaliency(CaptureSaliencyViews(g, cameras, sweep), g.ranges.scene_far, g.ranges.scene_near,
                               g.display->observer().z(), options.saliency);
  }
  return MakeRetarget(mode, *g.display, g.ranges, saliency, options);
}

}  // namespace lfd
