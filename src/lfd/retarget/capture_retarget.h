#pragma once
// The front end's retargeting from cameras (thesis 4.5.1): all-in-focus depth and colour of
// the central and two lateral modules of the placed scene (no retargeting yet), their
// saliency, and the function; then the back end converts every module through it (thesis
// 4.5.2, AllInFocusConverter::SetRetarget).

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/display/display.h"
#include "lfd/geometry/region_of_interest.h"
#include "lfd/lightfield/all_in_focus.h"
#include "lfd/retarget/retarget_function.h"

namespace lfd {

struct CaptureRetargetGeometry {
  const Display* display = nullptr;
  const Rig* rig = nullptr;
  Sim3d placed_from_world;  // the capture placed at the screen-filling scale
  RetargetRanges ranges;    // its region of interest's placed depth range and the display's
};

// PlacedFromWorld of the rig's region of interest with the capture's placement settings.
CaptureRetargetGeometry MakeCaptureRetargetGeometry(const Display& display, const Rig& rig,
                                                    const RegionOfInterest& roi, double behind_screen_fraction,
                                                    double pitch_deg);

// A capture placed metrically (an explicit display_from_world, no region of interest to fit):
// the placement as given and, as the region to fit, the depth range the cameras see in it
// (EstimateSceneDepthRange on `first_frame`; the display's comfortable range where it cannot
// be found), so the function fits what is there.
CaptureRetargetGeometry MakePlacedCaptureRetargetGeometry(const Display& display, const Rig& rig,
                                                          const Sim3d& display_from_world,
                                                          const std::vector<cv::Mat>& first_frame);

// The front end's retargeting kept over a video (thesis 4.5.1 at the frame rate): the three
// saliency views are swept at a quarter of the module resolution from the cameras at half theirs
// (cv::pyrDown, the rig's intrinsics scaled to match), with every plan built once — so a frame
// costs one pyrDown per camera, their pyramids and three 200×150 sweeps instead of three full
// module sweeps. The saliency histogram and its clusters need no more (docs/retargeting.md).
class CaptureRetargeter {
 public:
  // `view_step`: framebuffer pixels between a view's rays.
  CaptureRetargeter(const CaptureRetargetGeometry& geometry, const DepthSweepOptions& sweep, int view_step = 4);
  // Its plans refer to its own rig and mapping.
  CaptureRetargeter(const CaptureRetargeter&) = delete;
  CaptureRetargeter& operator=(const CaptureRetargeter&) = delete;
  // The three saliency views of one frame's camera images (one per rig camera, full size).
  std::vector<SaliencyView> Views(const std::vector<cv::Mat>& cameras);
  // The function of `mode` for one frame.
  RetargetResult Retarget(RetargetMode mode, const std::vector<cv::Mat>& cameras, const RetargetOptions& options);

 private:
  CaptureRetargetGeometry geometry_;
  Rig half_rig_;
  DepthSweepOptions sweep_;
  std::unique_ptr<DisplayDepthToScene> mapping_;
  std::vector<std::unique_ptr<ModuleRays>> rays_;
  std::vector<std::unique_ptr<DepthSweepPlan>> plans_;
  CameraPyramids pyramids_;
  std::vector<cv::Mat> half_;
};

// The rig whose images are cv::pyrDown of `rig`'s: half the size (rounded up), the intrinsics
// scaled to the same continuous pixel coordinates (texel i of the half image is centred where
// texel 2i of the full one is). InputError for a camera with lens distortion.
Rig HalfResolutionRig(const Rig& rig);

// The three saliency views from one frame's camera images, swept over the placed depth
// range with `sweep` (the depth range is the scene's, not the display's), at full module
// resolution (a still's analysis; a video's goes through CaptureRetargeter).
std::vector<SaliencyView> CaptureSaliencyViews(const CaptureRetargetGeometry& g, const std::vector<cv::Mat>& cameras,
                                               const DepthSweepOptions& sweep);

// The function of `mode` for one frame.
RetargetResult RetargetFromCapture(RetargetMode mode, const CaptureRetargetGeometry& g,
                                   const std::vector<cv::Mat>& cameras, const DepthSweepOptions& sweep,
                                   const RetargetOptions& options);

}  // namespace lfd
