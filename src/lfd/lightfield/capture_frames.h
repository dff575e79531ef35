#pragma once
// Reading capture folders (docs/formats.md, "Capture folders") — ray-traced by
// `lfd scene render-rig`, or laid out the same way from real cameras.

#include <filesystem>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/display/display.h"
#include "lfd/geometry/rigid3.h"

namespace lfd {

struct CaptureFolder {
  std::filesystem::path folder;
  Rig rig;
  int frames = 0;
  // How the captured scene is placed in a display (capture.json "placement"; defaults: the
  // ROI centre on the screen, no tilt).
  double behind_screen_fraction = 0.0;
  double pitch_deg = 0.0;
  std::optional<Sim3d> display_from_world;  // an explicit placement, when the scene had one
};

// Reads capture.json and rig.json; InputError naming the file and field when broken.
CaptureFolder OpenCapture(const std::filesystem::path& folder);

// display_from_world of the captured scene for `display`: the capture's explicit placement,
// or its rig's region of interest placed as the scene was (InputError when the rig has none).
Sim3d CaptureDisplayFromWorld(const CaptureFolder& capture, const Display& display);

// One multiview frame: an 8-bit BGR image per camera, in rig order. InputError naming the
// file when one is missing, unreadable or not its camera's size.
std::vector<cv::Mat> ReadCaptureFrame(const CaptureFolder& capture, int frame);

}  // namespace lfd
