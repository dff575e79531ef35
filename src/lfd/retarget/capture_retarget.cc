#include "lfd/retarget/capture_retarget.h"

#include "lfd/display/placement.h"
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
