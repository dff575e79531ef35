#pragma once
// H.264 coding of raw 3D frames (thesis 3.6, 3.7) through FFmpeg's libraries with libx264:
// zero-latency tuning, a fixed GOP, rate control by CRF or bitrate; decoded again to measure
// what the receiving nodes get.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace lfd {

struct H264Options {
  int crf = 23;            // constant rate factor (0–51), used when bitrate_kbps is 0
  int bitrate_kbps = 0;    // > 0: average-bitrate control instead of CRF
  int gop = 25;            // an I frame every `gop` frames
  std::string preset = "veryfast";  // x264 speed preset, ultrafast … veryslow
  double fps = 25.0;
  void Check() const;
};

// x264's speed presets, fastest first.
const std::vector<std::string>& X264Presets();

struct CodingReport {
  int frames = 0;
  double coded_bytes_per_frame = 0;
  double bitrate_mbps = 0;   // at options.fps
  // Decoded against uncompressed over the whole frame (Y'CbCr→BGR), mean over frames. For
  // packed raw 3D frames this counts the zeroed unused pixels and the padding too, which
  // inflates it: see coding_quality.h for the figures a viewer sees.
  double psnr_whole_frame_db = 0;
  double encode_fps = 0;     // frames encoded per second on this machine
  std::vector<int> frame_bytes;
};

// frames: CV_8UC3, all the same even size. Throws InputError when the encoder or decoder
// cannot be opened or a frame does not fit. `decoded`, when given, receives the decoded frames
// (BGR), what a receiving node works from.
CodingReport EncodeDecodeH264(const std::vector<cv::Mat>& frames, const H264Options& options,
                              std::vector<cv::Mat>* decoded = nullptr);

// The "before" figure: bytes of every image as JPEG (quality 90), summed.
size_t JpegBytes(const std::vector<cv::Mat>& images, int quality = 90);

}  // namespace lfd
