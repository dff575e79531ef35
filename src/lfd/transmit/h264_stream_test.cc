#include "lfd/transmit/h264_stream.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"
#include "lfd/util/psnr.h"

namespace lfd {
namespace {

cv::Mat Pattern(int i) {
  cv::Mat base(96, 128, CV_8UC3);
  cv::randu(base, 0, 255);  // the same noise each call: OpenCV's default RNG is reseeded below
  cv::GaussianBlur(base, base, cv::Size(9, 9), 2.0);
  cv::Mat shifted;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, i * 0.7, 0, 1, 0);
  cv::warpAffine(base, shifted, m, base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return shifted;
}

std::vector<cv::Mat> Frames(int n) {
  std::vector<cv::Mat> out;
  for (int i = 0; i < n; ++i) {
    cv::theRNG().state = 7;
    out.push_back(Pattern(i));
  }
  return out;
}

double Psnr(const cv::Mat& a, const cv::Mat& b) {
  return PsnrFromMse(cv::norm(a, b, cv::NORM_L2SQR) / static_cast<double>(a.total() * 3));
}

TEST(H264Stream, OnePacketPerFrameAndOneFrameBackPerPacket) {
  const std::vector<cv::Mat> frames = Frames(12);
  H264Options o;
  o.gop = 5;
  H264Encoder enc(128, 96, o);
  H264Decoder dec;
  for (size_t i = 0; i < frames.size(); ++i) {
    const H264Packet p = enc.Encode(frames[i]);
    EXPECT_EQ(p.keyframe, i % 5 == 0) << "frame " << i;
    const std::optional<cv::Mat> back = dec.Decode(p.bytes);
    ASSERT_TRUE(back.has_value()) << "frame " << i << " held back by the decoder";
    EXPECT_EQ(back->size(), frames[i].size());
    EXPECT_GT(Psnr(*back, frames[i]), 30.0) << "frame " << i;
  }
  EXPECT_FALSE(dec.Flush().has_value());
  EXPECT_EQ(enc.frames(), 12);
}

TEST(H264Stream, ADecoderJoiningAtAKeyframeDecodesWhatTheFirstOneDoes) {
  const std::vector<cv::Mat> frames = Frames(10);
  H264Options o;
  o.gop = 4;
  H264Encoder enc(128, 96, o);
  H264Decoder from_start, late;
  for (size_t i = 0; i < frames.size(); ++i) {
    const H264Packet p = enc.Encode(frames[i]);
    const std::optional<cv::Mat> a = from_start.Decode(p.bytes);
    ASSERT_TRUE(a.has_value());
    if (i < 4) continue;  // the late one joins at frame 4, a keyframe
    const std::optional<cv::Mat> b = late.Decode(p.bytes);
    ASSERT_TRUE(b.has_value());
    EXPECT_EQ(cv::norm(*a, *b, cv::NORM_INF), 0.0) << "frame " << i;
  }
}

TEST(H264Stream, AForcedKeyframeStartsANewDecoder) {
  const std::vector<cv::Mat> frames = Frames(6);
  H264Options o;
  o.gop = 100;
  H264Encoder enc(128, 96, o);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(enc.Encode(frames[static_cast<size_t>(i)]).keyframe, i == 0);
  enc.ForceKeyframe();
  const H264Packet k = enc.Encode(frames[3]);
  EXPECT_TRUE(k.keyframe);
  H264Decoder dec;
  const std::optional<cv::Mat> back = dec.Decode(k.bytes);
  ASSERT_TRUE(back.has_value());
  EXPECT_GT(Psnr(*back, frames[3]), 30.0);
  EXPECT_FALSE(enc.Encode(frames[4]).keyframe);
}

TEST(H264Stream, BadInputIsNamed) {
  EXPECT_THROW(H264Encoder(127, 96, {}), InputError);
  H264Encoder enc(128, 96, {});
  EXPECT_THROW(enc.Encode(cv::Mat(96, 130, CV_8UC3)), InputError);
  EXPECT_THROW(enc.Encode(cv::Mat(96, 128, CV_8UC1)), InputError);
  H264Decoder dec;
  EXPECT_THROW(dec.Decode(""), InputError);
  // Garbage is refused or completes no frame; it never crashes.
  std::string garbage(4000, '\0');
  for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>((i * 2654435761u) >> 13);
  try {
    EXPECT_FALSE(dec.Decode(garbage).has_value());
  } catch (const InputError&) {
  }
}

}  // namespace
}  // namespace lfd
