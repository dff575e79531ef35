#pragma once
// A multiview frame into a frame message and back (the front end's coding, a node's
// decoding): one part per camera, JPEG (the thesis' front end, 4.5.1), PNG (lossless) or raw
// BGR. The layout JSON says each part's camera size, so a node checks what it decodes.

#include <vector>

#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/cluster/frame_message.h"

namespace lfd {

struct FrameCodingOptions {
  FrameCodec codec = FrameCodec::kJpeg;
  int jpeg_quality = 90;
  void Check() const;
};

// cameras: 8-bit BGR, one per rig camera, in rig order.
FrameMessage EncodeMultiviewFrame(const Rig& rig, const std::vector<cv::Mat>& cameras, uint64_t frame_id,
                                  int64_t capture_time_ns, const FrameCodingOptions& options);

// The camera images of a message, in rig order; InputError naming the frame and part when a
// part is missing, repeated, undecodable or not its camera's size.
std::vector<cv::Mat> DecodeMultiviewFrame(const Rig& rig, const FrameMessage& message);

}  // namespace lfd
