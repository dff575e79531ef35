#include "lfd/transmit/video_coding.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"

namespace lfd {
namespace {

std::vector<cv::Mat> MovingPattern(int frames) {
  cv::Mat base(128, 160, CV_8UC3);
  cv::randu(base, 0, 255);
  cv::GaussianBlur(base, base, cv::Size(9, 9), 2.0);
  std::vector<cv::Mat> out;
  for (int i = 0; i < frames; ++i) {
    cv::Mat shifted;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, i * 0.7, 0, 1, 0);
    cv::warpAffine(base, shifted, m, base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    out.push_back(shifted);
  }
  return out;
}

TEST(VideoCoding, EncodesDecodesAndReportsRateAndQuality) {
  const std::vector<cv::Mat> frames = MovingPattern(30);
  H264Options o;
  o.crf = 20;
  const CodingReport r = EncodeDecodeH264(frames, o);
  EXPECT_EQ(r.frames, 30);
  EXPECT_EQ(r.frame_bytes.size(), 30u);
  EXPECT_GT(r.psnr_whole_frame_db, 30.0);
  EXPECT_LT(r.coded_bytes_per_frame, 128.0 * 160 * 3);  // it compresses
  // The I frames (every 25th) are the biggest.
  EXPECT_GT(r.frame_bytes[0], r.frame_bytes[5]);
  EXPECT_GT(r.frame_bytes[25], r.frame_bytes[24]);
  // Lower quality, fewer bytes.
  o.crf = 35;
  const CodingReport coarse = EncodeDecodeH264(frames, o);
  EXPECT_LT(coarse.coded_bytes_per_frame, r.coded_bytes_per_frame);
  EXPECT_LT(coarse.psnr_whole_frame_db, r.psnr_whole_frame_db);
  EXPECT_GT(JpegBytes(frames), 0u);
}

TEST(VideoCoding, BadInput) {
  EXPECT_THROW(EncodeDecodeH264({cv::Mat(11, 16, CV_8UC3)}, {}), InputError);
  EXPECT_THROW(EncodeDecodeH264({}, {}), InputError);
  EXPECT_THROW(EncodeDecodeH264({cv::Mat(16, 16, CV_8UC3), cv::Mat(18, 16, CV_8UC3)}, {}), InputError);
  H264Options o;
  o.crf = 99;
  EXPECT_THROW(o.Check(), InputError);
  H264Options typo;
  typo.preset = "ultrafst";
  EXPECT_THROW(typo.Check(), InputError);
}

TEST(VideoCoding, FasterPresetsSpendMoreBitsForTheSameQualityTarget) {
  const std::vector<cv::Mat> frames = MovingPattern(10);
  H264Options fast, slow;
  fast.preset = "ultrafast";
  slow.preset = "medium";
  const CodingReport a = EncodeDecodeH264(frames, fast), b = EncodeDecodeH264(frames, slow);
  EXPECT_GT(a.coded_bytes_per_frame, b.coded_bytes_per_frame);
  EXPECT_GT(a.psnr_whole_frame_db, 30.0);
}

}  // namespace
}  // namespace lfd
