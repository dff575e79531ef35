#include "lfd/cluster/frame_source.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "lfd/util/error.h"

namespace lfd {

struct LiveCameraSource::Devices {
  std::vector<cv::VideoCapture> captures;
};

LiveCameraSource::LiveCameraSource(const Rig& rig, const std::vector<std::string>& devices)
    : rig_(rig), names_(devices), devices_(std::make_unique<Devices>()) {
  LFD_REQUIRE(devices.size() == rig.cameras.size(), "cameras: {} devices for rig {}'s {} cameras", devices.size(),
              rig.name, rig.cameras.size());
  for (size_t c = 0; c < devices.size(); ++c) {
    cv::VideoCapture cap;
    const bool opened = cap.open(devices[c], cv::CAP_ANY);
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
