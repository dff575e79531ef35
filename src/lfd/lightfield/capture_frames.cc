#include "lfd/lightfield/capture_frames.h"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/scene/placement.h"
#include "lfd/util/error.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"

namespace lfd {

CaptureFolder OpenCapture(const std::filesystem::path& folder) {
  CaptureFolder c;
  c.folder = folder;
  const JsonValue j = JsonValue::Load(folder / "capture.json");
  if (!j.Has("format") || j.Get("format").AsString() != "lfd-capture") {
    j.FailMessage("not an lfd capture (expected \"format\": \"lfd-capture\")");
  }
  if (j.Get("version").AsInt() != 1) j.Get("version").Fail("version 1");
  c.frames = j.Get("frames").AsPositiveInt();
  c.rig = LoadRigFile(folder / (j.Has("rig") ? j.Get("rig").AsString() : "rig.json"));
  if (j.Has("placement")) {
    const JsonValue p = j.Get("placement");
    if (p.Has("behind_screen_fraction")) c.behind_screen_fraction = p.Get("behind_screen_fraction").AsDouble();
    if (p.Has("pitch_deg")) c.pitch_deg = p.Get("pitch_deg").AsDouble();
    if (p.Has("display_from_world")) {
      const JsonValue t = p.Get("display_from_world");
      const auto q = t.Get("rotation_wxyz").AsDoubleArray<4>();
      const auto tr = t.Get("translation").AsDoubleArray<3>();
      c.display_from_world = Sim3d(t.Get("scale").AsPositive(), Eigen::Quaterniond(q[0], q[1], q[2], q[3]),
                                   Eigen::Vector3d(tr[0], tr[1], tr[2]));
    }
  }
  return c;
}

Sim3d CaptureDisplayFromWorld(const CaptureFolder& capture, const Display& display) {
  if (capture.display_from_world) return *capture.display_from_world;
  LFD_REQUIRE(capture.rig.roi.has_value(),
              "{}: the rig has no \"roi\" (region of interest): add one to place the scene in the display",
              (capture.folder / "rig.json").string());
  return DisplayFromWorld(*capture.rig.roi, display, capture.behind_screen_fraction, capture.pitch_deg);
}

std::vector<cv::Mat> ReadCaptureFrame(const CaptureFolder& capture, int frame) {
  LFD_REQUIRE(frame >= 0 && frame < capture.frames, "{}: frame {} out of range (the capture has {} frames)",
              capture.folder.string(), frame, capture.frames);
  std::vector<cv::Mat> images;
  for (const Camera& cam : capture.rig.cameras) {
    const auto file = capture.folder / "frames" / fmt::format("{:06d}", frame) / (cam.name + ".png");
    cv::Mat image = ReadImage(file, cv::IMREAD_COLOR);
    LFD_REQUIRE(image.cols == cam.width && image.rows == cam.height,
                "{}: image is {}×{}, expected camera {}'s {}×{}", file.string(), image.cols, image.rows, cam.name,
                cam.width, cam.height);
    images.push_back(std::move(image));
  }
  return images;
}

}  // namespace lfd
