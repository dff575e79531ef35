#pragma once
// Placing a scene in a display (thesis 2.6, 2.7.1 Figure 2.8, 5.3.1): a similarity that
// scales the region of interest into the display volume (screen width and height, comfortable
// depth budget) and puts its centre on, or slightly behind, the screen plane. Depth
// retargeting (a later issue) replaces the z part of this mapping.

#include <optional>

#include "lfd/display/display.h"
#include "lfd/geometry/rigid3.h"
#include "lfd/scene/scene.h"

namespace lfd {

// scale = min(W / roi_x, H / roi_y, depth_budget / roi_z); rotation: the scene's pitch about
// x (none by default: world and display share axes); the ROI centre goes to
// (0, 0, −behind_screen_fraction · back comfortable depth). A scene's explicit
// display_from_world, when set, is returned instead.
Sim3d DisplayFromWorld(const Scene& scene, const Display& display);
// The same from a region of interest and the placement parameters alone (what a capture
// folder records, so conversions of the capture use the scene's placement).
Sim3d DisplayFromWorld(const RegionOfInterest& roi, const Display& display, double behind_screen_fraction,
                       double pitch_deg);

}  // namespace lfd
