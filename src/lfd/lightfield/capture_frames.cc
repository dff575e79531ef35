#include "lfd/lightfield/capture_frames.h"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "lfd/capture/rig_json.h"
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
  return c;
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
