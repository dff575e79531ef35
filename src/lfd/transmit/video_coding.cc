#include "lfd/transmit/video_coding.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>

#include "lfd/transmit/h264_stream.h"
#include "lfd/util/check.h"
#include "lfd/util/error.h"
#include "lfd/util/psnr.h"
#include "lfd/util/timer.h"

namespace lfd {

const std::vector<std::string>& X264Presets() {
  static const std::vector<std::string> presets = {"ultrafast", "superfast", "veryfast", "faster",  "fast",
                                                   "medium",    "slow",      "slower",   "veryslow"};
  return presets;
}

void H264Options::Check() const {
  LFD_REQUIRE(crf >= 0 && crf <= 51, "h264: crf must be 0…51, got {}", crf);
  LFD_REQUIRE(bitrate_kbps >= 0, "h264: bitrate must be ≥ 0, got {}", bitrate_kbps);
  LFD_REQUIRE(gop >= 1, "h264: gop must be ≥ 1, got {}", gop);
  LFD_REQUIRE(fps > 0, "h264: fps must be positive, got {}", fps);
  const std::vector<std::string>& presets = X264Presets();
  if (std::find(presets.begin(), presets.end(), preset) == presets.end()) {
    std::string names;
    for (const std::string& p : presets) names += (names.empty() ? "" : ", ") + p;
    ThrowInputError("h264: preset must be one of {}; got \"{}\"", names, preset);
  }
}

CodingReport EncodeDecodeH264(const std::vector<cv::Mat>& frames, const H264Options& o, std::vector<cv::Mat>* decoded_frames) {
  if (decoded_frames) decoded_frames->clear();
  o.Check();
  LFD_REQUIRE(!frames.empty(), "h264: no frames");
  const int w = frames[0].cols, h = frames[0].rows;
  LFD_REQUIRE(w % 2 == 0 && h % 2 == 0 && w > 0, "h264: frame size must be even, got {}×{}", w, h);
  for (const cv::Mat& f : frames) {
    LFD_REQUIRE(f.type() == CV_8UC3 && f.cols == w && f.rows == h, "h264: every frame must be {}×{} colour", w, h);
  }
  H264Encoder encoder(w, h, o);
  H264Decoder decoder;
  CodingReport report;
  double psnr_sum = 0;
  int decoded_count = 0;
  double encode_seconds = 0;
  auto measure = [&](const cv::Mat& bgr) {
    LFD_CHECK_LT(decoded_count, static_cast<int>(frames.size()));
    // PSNR over all channels (SSIM would cost seconds per large packed frame).
    const double mse = cv::norm(frames[static_cast<size_t>(decoded_count)], bgr, cv::NORM_L2SQR) /
                       static_cast<double>(bgr.total() * 3);
    psnr_sum += PsnrFromMse(mse);
    ++decoded_count;
    if (decoded_frames) decoded_frames->push_back(bgr);
  };
  for (const cv::Mat& f : frames) {
    Timer t;
    const H264Packet packet = encoder.Encode(f);
    encode_seconds += t.ElapsedSeconds();
    report.frame_bytes.push_back(static_cast<int>(packet.bytes.size()));
    if (const std::optional<cv::Mat> bgr = decoder.Decode(packet.bytes)) measure(*bgr);
  }
  while (const std::optional<cv::Mat> bgr = decoder.Flush()) measure(*bgr);

  report.frames = static_cast<int>(frames.size());
  double total = 0;
  for (int b : report.frame_bytes) total += b;
  report.coded_bytes_per_frame = total / report.frames;
  report.bitrate_mbps = report.coded_bytes_per_frame * 8.0 * o.fps / 1e6;
  report.psnr_whole_frame_db = decoded_count > 0 ? psnr_sum / decoded_count : 0.0;
  report.encode_fps = encode_seconds > 0 ? report.frames / encode_seconds : 0.0;
  LFD_REQUIRE(decoded_count == report.frames, "h264: decoded {} of {} frames", decoded_count, report.frames);
  return report;
}

size_t JpegBytes(const std::vector<cv::Mat>& images, int quality) {
  size_t total = 0;
  std::vector<uchar> bytes;
  for (const cv::Mat& m : images) {
    cv::imencode(".jpg", m, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
    total += bytes.size();
  }
  return total;
}

}  // namespace lfd
