#include "lfd/scene/placement.h"

namespace lfd {

Sim3d DisplayFromWorld(const Scene& scene, const Display& display) {
  if (scene.display_from_world) return *scene.display_from_world;
  return DisplayFromWorld(scene.roi, display, scene.behind_screen_fraction, scene.placement_pitch_deg);
}

Sim3d PlacedFromWorld(const Scene& scene, const Display& display) {
  if (scene.display_from_world) return *scene.display_from_world;
  return PlacedFromWorld(scene.roi, display, scene.behind_screen_fraction, scene.placement_pitch_deg);
}

}  // namespace lfd
