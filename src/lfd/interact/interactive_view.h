#pragma once
// Rendering what the hands do (docs/interaction.md "Rendering"): the interactive scenes — the
// direct-touch study's tiles, or any scene moved by the object gestures — ray-traced into the
// module columns one eye samples (emulate/seen_modules.h) and shown by the emulator, with the
// hand's fingertip drawn where that eye sees it.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lfd/display/display.h"
#include "lfd/emulate/emulator.h"
#include "lfd/geometry/rigid3.h"
#include "lfd/interact/leap_calibration.h"
#include "lfd/interact/object_gestures.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/scene.h"

namespace lfd {

// One trial of the direct-touch study (thesis 5.4.2): three tiles, centres in display mm, one
// of them the red target.
struct TouchTrial {
  static constexpr double kThicknessMm = 5.0;
  std::array<Eigen::Vector3d, 3> tiles{};
  int target = 0;
  double tile_mm = 30.0;  // edge of a tile's square face (tiles are kThicknessMm thick)
  // The centres of the tiles' front faces, what a fingertip touches.
  std::vector<Eigen::Vector3d> Faces() const {
    std::vector<Eigen::Vector3d> faces;
    for (const Eigen::Vector3d& c : tiles) faces.push_back(c + Eigen::Vector3d(0, 0, kThicknessMm / 2));
    return faces;
  }
};

// The tiles as a scene in display millimetres (display_from_world set: metres → mm): grey
// tiles, the target red, on a dark background.
Scene TilesScene(const TouchTrial& trial);

// The scene's display_from_world with the object's pose applied about the display's origin
// (the screen centre, where the gestures' positions are measured).
Sim3d PosedDisplayFromWorld(const Sim3d& display_from_world, const ObjectPose& pose);

// Where the Leap sits when no calibration is given (thesis 5.2): axes parallel to the
// display's, a palm 200 mm above the device at the screen's centre height, the device's
// origin at the middle of the comfortable depth in front.
Affine34 DefaultDisplayFromLeap(const Display& display);

// Where an eye at `eye` sees the display point `p` (a real fingertip in front of the screen),
// in the emulator's output pixels; nullopt when p is not between the eye and the screen's plane side.
std::optional<Eigen::Vector2d> ViewPixelOf(const Display& display, const Emulator& emulator, const Eigen::Vector3d& eye,
                                           const Eigen::Vector3d& p);

// The fingertip as a ring (filled when touching) and a caption in the top-left corner.
void DrawOverlay(cv::Mat& view, const std::optional<Eigen::Vector2d>& fingertip, bool touching, const std::string& caption);

// One emulated view from `eye` of the scene `tracer` was baked with (in the display frame):
// only the module columns that eye sees are traced.
cv::Mat RenderInteractiveView(const RayTracer& tracer, const Display& display, const Emulator& emulator, const Eigen::Vector3d& eye,
                              int64_t* rays = nullptr);

}  // namespace lfd
