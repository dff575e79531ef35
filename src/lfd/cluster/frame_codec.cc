#include "lfd/cluster/frame_codec.h"

#include <cstring>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {

void FrameCodingOptions::Check() const {
  LFD_REQUIRE(codec != FrameCodec::kH264, "frame coding: h264 is the packed path's, not a per-camera codec");
  LFD_REQUIRE(jpeg_quality >= 1 && jpeg_quality <= 100, "frame coding: jpeg_quality {} must be 1…100", jpeg_quality);
}

std::string EncodeImageBytes(const cv::Mat& im, FrameCodec codec, int jpeg_quality, const std::string& what) {
  if (codec == FrameCodec::kRaw) {
    const cv::Mat cont = im.isContinuous() ? im : im.clone();
    return std::string(reinterpret_cast<const char*>(cont.data), cont.total() * cont.elemSize());
  }
  LFD_REQUIRE(codec == FrameCodec::kJpeg || codec == FrameCodec::kPng, "{}: {} codes frames, not single images; expected raw, jpeg or png", what,
              FrameCodecName(codec));
  std::vector<uint8_t> buf;
  const bool jpeg = codec == FrameCodec::kJpeg;
  LFD_REQUIRE(cv::imencode(jpeg ? ".jpg" : ".png", im, buf,
                           jpeg ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, jpeg_quality} : std::vector<int>{}),
              "{} could not be encoded as {}", what, FrameCodecName(codec));
  return std::string(buf.begin(), buf.end());
}

cv::Mat DecodeImageBytes(const FramePart& p, cv::Size size, const std::string& what) {
  cv::Mat im;
  if (p.codec == FrameCodec::kRaw) {
    const size_t expected = static_cast<size_t>(size.area()) * 3;
    LFD_REQUIRE(p.bytes.size() == expected, "{} raw part is {} bytes, expected {} ({}×{} BGR)", what, p.bytes.size(),
                expected, size.width, size.height);
    im = cv::Mat(size, CV_8UC3);
    std::memcpy(im.data, p.bytes.data(), expected);
  } else if (p.codec == FrameCodec::kJpeg || p.codec == FrameCodec::kPng) {
    const cv::Mat buf(1, static_cast<int>(p.bytes.size()), CV_8U, const_cast<char*>(p.bytes.data()));
    im = p.bytes.empty() ? cv::Mat() : cv::imdecode(buf, cv::IMREAD_COLOR);
    LFD_REQUIRE(!im.empty(), "{} {} part does not decode", what, FrameCodecName(p.codec));
  } else {
    ThrowInputError("{} part is {}; expected raw, jpeg or png for a single image", what, FrameCodecName(p.codec));
  }
  LFD_REQUIRE(im.size() == size, "{} decoded to {}×{}, expected {}×{}", what, im.cols, im.rows, size.width, size.height);
  return im;
}

void DecodeInParallel(size_t count, const std::function<void(size_t)>& decode) {
  std::vector<std::string> errors(count);
  ParallelFor(static_cast<int64_t>(count), 1, [&](int64_t begin, int64_t end, int) {
    for (int64_t k = begin; k < end; ++k) {
      try {
        decode(static_cast<size_t>(k));
      } catch (const std::exception& e) {
        errors[static_cast<size_t>(k)] = e.what();
      }
    }
  });
  for (const std::string& e : errors) {
    if (!e.empty()) throw InputError(e);
  }
}

FrameMessage EncodeMultiviewFrame(const Rig& rig, const std::vector<cv::Mat>& cameras, uint64_t frame_id,
                                  int64_t capture_time_ns, const FrameCodingOptions& o) {
  o.Check();
  LFD_REQUIRE(cameras.size() == rig.cameras.size(), "frame {}: {} images for rig {}'s {} cameras", frame_id,
              cameras.size(), rig.name, rig.cameras.size());
  FrameMessage m;
  m.frame_id = frame_id;
  m.capture_time_ns = capture_time_ns;
  nlohmann::json sizes = nlohmann::json::array();
  for (size_t c = 0; c < cameras.size(); ++c) {
    const cv::Mat& im = cameras[c];
    LFD_REQUIRE(im.type() == CV_8UC3 && im.cols == rig.cameras[c].width && im.rows == rig.cameras[c].height,
                "frame {}: camera {} image is {}×{} (type {}), expected {}×{} 8-bit BGR", frame_id, rig.cameras[c].name,
                im.cols, im.rows, im.type(), rig.cameras[c].width, rig.cameras[c].height);
    m.parts.push_back({static_cast<uint16_t>(c), o.codec,
                       EncodeImageBytes(im, o.codec, o.jpeg_quality,
                                        fmt::format("frame {}: camera {}", frame_id, rig.cameras[c].name))});
    sizes.push_back({im.cols, im.rows});
  }
  m.layout_json = nlohmann::json{{"kind", "cameras"}, {"rig", rig.name}, {"sizes", sizes}}.dump();
  return m;
}

std::vector<cv::Mat> DecodeMultiviewFrame(const Rig& rig, const FrameMessage& m) {
  std::vector<cv::Mat> out(rig.cameras.size());
  std::vector<bool> sent(rig.cameras.size(), false);
  for (size_t k = 0; k < m.parts.size(); ++k) {
    const FramePart& p = m.parts[k];
    LFD_REQUIRE(p.camera < out.size(), "frame {}: part {} is for camera {}, rig {} has {}", m.frame_id, k, p.camera,
                rig.name, out.size());
    LFD_REQUIRE(!sent[p.camera], "frame {}: camera {} sent twice (part {})", m.frame_id, p.camera, k);
    sent[p.camera] = true;
  }
  for (size_t c = 0; c < out.size(); ++c) {
    LFD_REQUIRE(sent[c], "frame {}: no image for camera {}", m.frame_id, rig.cameras[c].name);
  }
  DecodeInParallel(m.parts.size(), [&](size_t k) {
    const FramePart& p = m.parts[k];
    const Camera& cam = rig.cameras[p.camera];
    out[p.camera] = DecodeImageBytes(p, {cam.width, cam.height}, fmt::format("frame {}: camera {}", m.frame_id, cam.name));
  });
  return out;
}

}  // namespace lfd
