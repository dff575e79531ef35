#pragma once
// Placing a region of interest in a display (thesis 2.6, 2.7.1 Figure 2.8, 5.3.1): a
// similarity that scales the region of interest into the display volume (screen width and
// height, comfortable depth budget) and puts its centre on, or slightly behind, the screen
// plane. It lives here, below the scene loaders and the ray tracer, so that conversion and
// render nodes place captures without linking them. Depth retargeting replaces the z part of
// this mapping (PlacedFromWorld, then display/depth_retarget.h).

#include <utility>

#include "lfd/display/display.h"
#include "lfd/geometry/region_of_interest.h"
#include "lfd/geometry/rigid3.h"

namespace lfd {

// scale = min(W / roi_x, H / roi_y, depth_budget / roi_z); rotation: pitch_deg about x (none
// by default: world and display share axes); the ROI centre goes to
// (0, 0, −behind_screen_fraction · back comfortable depth).
Sim3d DisplayFromWorld(const RegionOfInterest& roi, const Display& display, double behind_screen_fraction,
                       double pitch_deg);

// The *placed* frame of depth retargeting (thesis 4.4): the same rotation and centre target,
// at the scale that fills the screen, scale = min(W / roi_x, H / roi_y); the depth is left to
// the retargeting map (display/depth_retarget.h).
Sim3d PlacedFromWorld(const RegionOfInterest& roi, const Display& display, double behind_screen_fraction,
                      double pitch_deg);

// The z range {far, near} (mm, far < near) of the region of interest's corners in a frame.
std::pair<double, double> RoiDepthRange(const RegionOfInterest& roi, const Sim3d& frame_from_world);

}  // namespace lfd
