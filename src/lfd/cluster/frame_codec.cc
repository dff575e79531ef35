#include "lfd/cluster/frame_codec.h"

#include <cstring>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {

void FrameCodingOptions::Check() const {
  LFD_REQUIRE(codec != FrameCodec::kH264, "frame coding: h264 is the packed path's, not a per-camera codec");
  LFD_REQUIRE(jpeg_quality >= 1 && jpeg_quality <= 100, "frame coding: jpeg_quality {} must be 1…100", jpeg_quality);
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
    FramePart p;
    p.camera = static_cast<uint16_t>(c);
    p.codec = o.codec;
    if (o.codec == FrameCodec::kRaw) {
      const cv::Mat cont = im.isContinuous() ? im : im.clone();
      p.bytes.assign(reinterpret_cast<const char*>(cont.data), cont.total() * cont.elemSize());
    } else {
      std::vector<uint8_t> buf;
      const std::vector<int> params =
          o.codec == FrameCodec::kJpeg ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality} : std::vector<int>{};
      LFD_REQUIRE(cv::imencode(o.codec == FrameCodec::kJpeg ? ".jpg" : ".png", im, buf, params),
                  "frame {}: camera {} could not be encoded", frame_id, rig.cameras[c].name);
      p.bytes.assign(buf.begin(), buf.end());
    }
    m.parts.push_back(std::move(p));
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
  // One camera per task; the first failure is reported.
  std::vector<std::string> errors(m.parts.size());
  ParallelFor(static_cast<int64_t>(m.parts.size()), 1, [&](int64_t begin, int64_t end, int) {
    for (int64_t k = begin; k < end; ++k) {
      const FramePart& p = m.parts[static_cast<size_t>(k)];
      const Camera& cam = rig.cameras[p.camera];
      try {
        cv::Mat im;
        if (p.codec == FrameCodec::kRaw) {
          const size_t expected = static_cast<size_t>(cam.width) * static_cast<size_t>(cam.height) * 3;
          LFD_REQUIRE(p.bytes.size() == expected, "frame {}: camera {} raw part is {} bytes, expected {} ({}×{} BGR)",
                      m.frame_id, cam.name, p.bytes.size(), expected, cam.width, cam.height);
          im = cv::Mat(cam.height, cam.width, CV_8UC3);
          std::memcpy(im.data, p.bytes.data(), expected);
        } else if (p.codec == FrameCodec::kJpeg || p.codec == FrameCodec::kPng) {
          const cv::Mat buf(1, static_cast<int>(p.bytes.size()), CV_8U, const_cast<char*>(p.bytes.data()));
          im = p.bytes.empty() ? cv::Mat() : cv::imdecode(buf, cv::IMREAD_COLOR);
          LFD_REQUIRE(!im.empty(), "frame {}: camera {} {} part does not decode", m.frame_id, cam.name,
                      FrameCodecName(p.codec));
        } else {
          ThrowInputError("frame {}: camera {} part is {}, which the camera path does not read", m.frame_id, cam.name,
                          FrameCodecName(p.codec));
        }
        LFD_REQUIRE(im.cols == cam.width && im.rows == cam.height, "frame {}: camera {} decoded to {}×{}, expected {}×{}",
                    m.frame_id, cam.name, im.cols, im.rows, cam.width, cam.height);
        out[p.camera] = im;
      } catch (const std::exception& e) {
        errors[static_cast<size_t>(k)] = e.what();
      }
    }
  });
  for (const std::string& e : errors) {
    if (!e.empty()) throw InputError(e);
  }
  return out;
}

}  // namespace lfd
