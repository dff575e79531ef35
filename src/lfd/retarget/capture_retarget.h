#pragma once
// The front end's retargeting from cameras (thesis 4.5.1): all-in-focus depth and colour of
// the central and two lateral modules of the placed scene (no retargeting yet), their
// saliency, and the function; then the back end converts every module through it (thesis
// 4.5.2, AllInFocusConverter::SetRetarget).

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

// The three saliency views from one frame's camera images, swept over the placed depth
// range with `sweep` (the depth range is the scene's, not the display's).
std::vector<SaliencyView> CaptureSaliencyViews(const CaptureRetargetGeometry& g, const std::vector<cv::Mat>& cameras,
                                               const DepthSweepOptions& sweep);

// The function of `mode` for one frame.
RetargetResult RetargetFromCapture(RetargetMode mode, const CaptureRetargetGeometry& g,
                                   const std::vector<cv::Mat>& cameras, const DepthSweepOptions& sweep,
                                   const RetargetOptions& options);

}  // namespace lfd
