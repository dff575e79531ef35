#pragma once
// Placing a scene in a display: its region of interest placed as display/placement.h says,
// unless the scene gives its own display_from_world.

#include "lfd/display/placement.h"
#include "lfd/scene/scene.h"

namespace lfd {

// The scene's explicit display_from_world when set, else its ROI placed with the scene's
// behind-screen fraction and pitch.
Sim3d DisplayFromWorld(const Scene& scene, const Display& display);

// The placed frame of depth retargeting (display/placement.h PlacedFromWorld) for the scene;
// a scene with an explicit display_from_world keeps it.
Sim3d PlacedFromWorld(const Scene& scene, const Display& display);

}  // namespace lfd
