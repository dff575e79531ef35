#include "lfd/cluster/frame_source.h"

#include <filesystem>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "lfd/util/error.h"
#include "lfd/util/file_io.h"

namespace lfd {

CaptureFrameSource::CaptureFrameSource(const CaptureFolder& capture, bool preload, size_t max_preload_bytes)
    : capture_(capture), reader_(capture) {
  if (!preload) return;
  size_t per_frame = 0;
  for (const Camera& c : capture.rig.cameras) per_frame += static_cast<size_t>(c.width) * static_cast<size_t>(c.height) * 3;
  LFD_REQUIRE(per_frame * static_cast<size_t>(capture.frames) <= max_preload_bytes,
              "{}: preloading {} frames takes {:.1f} GB, more than the {:.1f} GB allowed", capture.folder.string(),
              capture.frames, per_frame * static_cast<double>(capture.frames) / 1e9, max_preload_bytes / 1e9);
  for (int f = 0; f < capture.frames; ++f) preloaded_.push_back(reader_.Read(f));
}

std::vector<cv::Mat> CaptureFrameSource::Read(int index) {
  const int f = index % capture_.frames;
  return preloaded_.empty() ? reader_.Read(f) : preloaded_[static_cast<size_t>(f)];
}

struct LiveCameraSource::Devices {
  std::vector<cv::VideoCapture> captures;
};

LiveCameraSource::LiveCameraSource(const Rig& rig, const std::vector<std::string>& devices)
    : rig_(rig), names_(devices), devices_(std::make_unique<Devices>()) {
  LFD_REQUIRE(devices.size() == rig.cameras.size(), "cameras: {} devices for rig {}'s {} cameras", devices.size(),
              rig.name, rig.cameras.size());
  for (size_t c = 0; c < devices.size(); ++c) {
    LFD_REQUIRE(std::filesystem::exists(devices[c]), "camera {} ({}): no such device or file", rig.cameras[c].name,
                devices[c]);
    // V4L2 for devices, FFmpeg for files: CAP_ANY would try every backend OpenCV has
    // (GStreamer, IEEE 1394 through libusb, …), slowly and leaking in some.
    const bool device = devices[c].rfind("/dev/", 0) == 0;
    const int api = device ? cv::CAP_V4L2 : cv::CAP_FFMPEG;
    if (!device) RequireRegularFile(devices[c], kVideoFileBound);  // a FIFO would block FFmpeg
    cv::VideoCapture cap;
    const bool opened = cap.open(devices[c], api);
    LFD_REQUIRE(opened && cap.isOpened(), "camera {} ({}): cannot be opened", rig.cameras[c].name, devices[c]);
    // Ask a device for the rig camera's size; files keep theirs and are checked per frame.
    cap.set(cv::CAP_PROP_FRAME_WIDTH, rig.cameras[c].width);
    cap.set(cv::CAP_PROP_FRAME_HEIGHT, rig.cameras[c].height);
    devices_->captures.push_back(std::move(cap));
  }
}

LiveCameraSource::~LiveCameraSource() = default;

std::vector<cv::Mat> LiveCameraSource::Read(int) {
  auto& caps = devices_->captures;
  for (size_t c = 0; c < caps.size(); ++c) {
    LFD_REQUIRE(caps[c].grab(), "camera {} ({}): no frame to grab", rig_.cameras[c].name, names_[c]);
  }
  std::vector<cv::Mat> out(caps.size());
  for (size_t c = 0; c < caps.size(); ++c) {
    cv::Mat im;
    LFD_REQUIRE(caps[c].retrieve(im) && !im.empty(), "camera {} ({}): the grabbed frame cannot be retrieved",
                rig_.cameras[c].name, names_[c]);
    if (im.type() == CV_8UC1) cv::cvtColor(im, im, cv::COLOR_GRAY2BGR);
    const Camera& cam = rig_.cameras[c];
    LFD_REQUIRE(im.type() == CV_8UC3 && im.cols == cam.width && im.rows == cam.height,
                "camera {} ({}): frame is {}×{}, rig {} says {}×{} 8-bit colour", cam.name, names_[c], im.cols, im.rows,
                rig_.name, cam.width, cam.height);
    out[c] = im;
  }
  return out;
}

}  // namespace lfd
