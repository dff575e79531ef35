#pragma once
// Reading capture folders (docs/formats.md, "Capture folders") — ray-traced by
// `lfd scene render-rig`, or laid out the same way from real cameras.

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"

namespace lfd {

struct CaptureFolder {
  std::filesystem::path folder;
  Rig rig;
  int frames = 0;
};

// Reads capture.json and rig.json; InputError naming the file and field when broken.
CaptureFolder OpenCapture(const std::filesystem::path& folder);

// One multiview frame: an 8-bit BGR image per camera, in rig order. InputError naming the
// file when one is missing, unreadable or not its camera's size.
std::vector<cv::Mat> ReadCaptureFrame(const CaptureFolder& capture, int frame);

}  // namespace lfd
