#pragma once
// H.264 one frame at a time (thesis 3.6–3.7; the live cluster's packed path, docs/cluster.md):
// an encoder that turns each frame into its packet at once (x264 zero-latency tuning, no B
// frames, an IDR frame with its parameter sets every `gop` frames) and a decoder that turns
// each packet into its frame at once. EncodeDecodeH264 (video_coding.h) is both over a list.

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "lfd/transmit/video_coding.h"

namespace lfd {

struct H264Packet {
  std::string bytes;
  bool keyframe = false;  // an IDR frame: a decoder can start here
};

class H264Encoder {
 public:
  // Frames of width × height (even, positive); InputError when libx264 cannot be opened.
  H264Encoder(int width, int height, const H264Options& options);
  ~H264Encoder();
  H264Encoder(const H264Encoder&) = delete;
  H264Encoder& operator=(const H264Encoder&) = delete;
  // The packet of one CV_8UC3 frame of the encoder's size (InputError otherwise). Zero-latency
  // x264 holds nothing back, so every frame gives one packet.
  H264Packet Encode(const cv::Mat& bgr);
  // A keyframe next, whatever the GOP says (a new stream, a receiver that asked).
  void ForceKeyframe() { force_keyframe_ = true; }
  int64_t frames() const { return pts_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int64_t pts_ = 0;
  bool force_keyframe_ = false;
};

class H264Decoder {
 public:
  H264Decoder();
  ~H264Decoder();
  H264Decoder(const H264Decoder&) = delete;
  H264Decoder& operator=(const H264Decoder&) = delete;
  // The BGR frame of one packet; nullopt when the packet completes no frame. InputError when
  // the decoder refuses the packet (corrupt data, or a stream joined before its keyframe).
  std::optional<cv::Mat> Decode(std::string_view packet);
  // Frames still inside the decoder at the end of a stream, one per call; nullopt when none.
  std::optional<cv::Mat> Flush();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lfd
