#pragma once
// Reading capture folders (docs/formats.md, "Capture folders") — ray-traced by
// `lfd scene render-rig`, or laid out the same way from real cameras.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/display/display.h"
#include "lfd/geometry/rigid3.h"
#include "lfd/util/json.h"

namespace lfd {

struct CaptureFolder {
  std::filesystem::path folder;
  Rig rig;
  int frames = 0;
  // capture.json "video": one video file per camera, a path pattern with {camera} (e.g.
  // "videos/{camera}.mp4"), instead of an image per camera and frame. Empty: image frames.
  std::string video_pattern;
  // capture.json "colour": the image of a camera and frame, a path pattern with {camera} and
  // {frame} or {frame:06d} (default "frames/{frame:06d}/{camera}.png").
  std::string colour_pattern = "frames/{frame:06d}/{camera}.png";
  // How the captured scene is placed in a display (capture.json "placement"; defaults: the
  // ROI centre on the screen, no tilt).
  double behind_screen_fraction = 0.0;
  double pitch_deg = 0.0;
  std::optional<Sim3d> display_from_world;  // an explicit placement, when the scene had one
};

// Reads capture.json and rig.json; InputError naming the file and field when broken, when a path
// it names ("rig", "colour", "depth", "video", expanded per camera) escapes the capture's folder
// (by "..", an absolute path or a link), and, for video captures, naming a camera's video file
// that is missing, unreadable or shorter than the capture's frame count.
CaptureFolder OpenCapture(const std::filesystem::path& folder);
// The same from capture.json already parsed (its rig file and videos are read from `folder`).
CaptureFolder CaptureFromJson(const JsonValue& capture_json, const std::filesystem::path& folder);

// display_from_world of the captured scene for `display`: the capture's explicit placement,
// or its rig's region of interest placed as the scene was (InputError when the rig has none).
Sim3d CaptureDisplayFromWorld(const CaptureFolder& capture, const Display& display);

// One multiview frame: an 8-bit BGR image per camera, in rig order. InputError naming the
// file when one is missing, unreadable or not its camera's size.
std::vector<cv::Mat> ReadCaptureFrame(const CaptureFolder& capture, int frame);

// Reads frame after frame; for video captures it keeps every camera's video open and decodes
// in order (seeking only when frames are skipped), where ReadCaptureFrame opens them per call.
class CaptureFrameReader {
 public:
  explicit CaptureFrameReader(const CaptureFolder& capture);
  ~CaptureFrameReader();
  std::vector<cv::Mat> Read(int frame);

 private:
  struct Videos;
  const CaptureFolder& capture_;
  std::unique_ptr<Videos> videos_;
};

// The colour image of camera `camera` at `frame` in an image-frame capture; InputError naming
// capture.json's "colour" when it lies outside the capture's folder (a frame's file may be a
// link out of it).
std::filesystem::path CaptureColourFile(const CaptureFolder& capture, const std::string& camera, int frame);

// The video file of camera `camera` in a video capture (InputError as above, naming "video").
std::filesystem::path CaptureVideoFile(const CaptureFolder& capture, const std::string& camera);

}  // namespace lfd
