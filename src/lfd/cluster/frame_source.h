#pragma once
// Where the front end's multiview frames come from (docs/cluster.md "Sources"): a capture
// folder (image frames or one video per camera; looped), or live cameras through OpenCV's
// VideoCapture (V4L2 device paths such as /dev/video0, or anything VideoCapture opens), all
// cameras grabbed first and then retrieved, so their exposures are as close in time as
// software synchronisation allows.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/lightfield/capture_frames.h"

namespace lfd {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const Rig& rig() const = 0;
  // Frames a pass holds; 0: endless (live).
  virtual int frames() const = 0;
  // Frame `index` (taken modulo frames() for finite sources; live sources give the next one).
  // 8-bit BGR, one per rig camera, in rig order; InputError naming the source on failure.
  virtual std::vector<cv::Mat> Read(int index) = 0;
};

class CaptureFrameSource : public FrameSource {
 public:
  // preload: read every frame once, at start, and serve them from memory (as cameras deliver
  // frames: no file decoding in the loop); InputError when they would take more than
  // `max_preload_bytes`.
  explicit CaptureFrameSource(const CaptureFolder& capture, bool preload = false,
                              size_t max_preload_bytes = size_t{4} << 30);
  const Rig& rig() const override { return capture_.rig; }
  int frames() const override { return capture_.frames; }
  std::vector<cv::Mat> Read(int index) override;

 private:
  const CaptureFolder& capture_;
  CaptureFrameReader reader_;
  std::vector<std::vector<cv::Mat>> preloaded_;
};

class LiveCameraSource : public FrameSource {
 public:
  // One device per rig camera, in rig order. InputError naming the device when it does not
  // open, or the count differs from the rig's.
  LiveCameraSource(const Rig& rig, const std::vector<std::string>& devices);
  ~LiveCameraSource() override;
  const Rig& rig() const override { return rig_; }
  int frames() const override { return 0; }
  // Grabs every camera, then retrieves every one; InputError naming the device whose grab or
  // retrieve fails or whose image is not its rig camera's size.
  std::vector<cv::Mat> Read(int index) override;

 private:
  struct Devices;
  const Rig& rig_;
  std::vector<std::string> names_;
  std::unique_ptr<Devices> devices_;
};

}  // namespace lfd
