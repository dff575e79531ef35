#pragma once
// A multiview frame into a frame message and back (the front end's coding, a node's
// decoding): one part per camera, JPEG (the thesis' front end, 4.5.1), PNG (lossless) or raw
// BGR. The layout JSON says each part's camera size, so a node checks what it decodes.

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/cluster/frame_message.h"
#include "lfd/util/json.h"

namespace lfd {

struct FrameCodingOptions {
  FrameCodec codec = FrameCodec::kJpeg;
  int jpeg_quality = 90;
  void Check() const;
};

// One 8-bit BGR image as a part's bytes: its rows raw, JPEG (jpeg_quality) or PNG. `what`
// names the image in errors ("frame 3: camera cam07").
std::string EncodeImageBytes(const cv::Mat& image, FrameCodec codec, int jpeg_quality, const std::string& what);
// A part's image, which must be `size` (raw: exactly its BGR bytes; JPEG, PNG: decodable to
// that size); InputError "<what> raw part is N bytes, expected …", "<what> jpeg part does not
// decode", "<what> decoded to W×H, expected …", or naming a codec such parts do not carry.
cv::Mat DecodeImageBytes(const FramePart& part, cv::Size size, const std::string& what);
// decode(k) for every k < count in parallel; the first InputError (in k order) is rethrown
// once all have run — a frame's parts are decoded on every core.
void DecodeInParallel(size_t count, const std::function<void(size_t)>& decode);

// cameras: 8-bit BGR, one per rig camera, in rig order.
FrameMessage EncodeMultiviewFrame(const Rig& rig, const std::vector<cv::Mat>& cameras, uint64_t frame_id,
                                  int64_t capture_time_ns, const FrameCodingOptions& options);

// The camera images of a message, in rig order; InputError naming the frame and part when a
// part is missing, repeated, undecodable or not its camera's size, or naming the field when
// the layout is not CheckMultiviewLayout's.
std::vector<cv::Mat> DecodeMultiviewFrame(const Rig& rig, const FrameMessage& message);
// A whole-cameras message's layout JSON, checked as strictly as capture.json: an object of
// "kind": "cameras", "rig" (a string), "sizes" (one [width, height] per rig camera, integers,
// each its camera's size) and an optional "session"; any other key is named. InputError
// "frame N layout: <field>: …".
void CheckMultiviewLayout(const Rig& rig, const FrameMessage& message);

// A stream session id as the layout JSON carries it: 16 lower-case hexadecimal digits
// (stream_coding.h); InputError naming the field otherwise.
uint64_t ParseStreamSession(const JsonValue& session);

}  // namespace lfd
