#include "lfd/cluster/frame_codec.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/util/error.h"


namespace lfd {
namespace {

Rig SmallRig() {
  return RigFromJson(JsonValue::Parse(R"({"name": "small", "generate": {"layout": "linear", "count": 3,
      "baseline": 0.3, "distance": 1.0, "resolution": [64, 48], "fov_deg": 50}})", "rig.json"));
}

std::vector<cv::Mat> Images(const Rig& rig) {
  std::vector<cv::Mat> out;
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    cv::Mat im(rig.cameras[c].height, rig.cameras[c].width, CV_8UC3);
    cv::randu(im, 0, 255);
    cv::GaussianBlur(im, im, {5, 5}, 1.5);  // photo-like, so JPEG has something to keep
    out.push_back(im);
  }
  return out;
}

TEST(FrameCodec, LosslessCodecsGiveTheCamerasBackExactlyAndJpegClosely) {
  const Rig rig = SmallRig();
  const std::vector<cv::Mat> cams = Images(rig);
  for (FrameCodec codec : {FrameCodec::kRaw, FrameCodec::kPng, FrameCodec::kJpeg}) {
    FrameCodingOptions o;
    o.codec = codec;
    const FrameMessage m = DecodeFrameMessage(EncodeFrameMessage(EncodeMultiviewFrame(rig, cams, 9, 77, o)));
    const std::vector<cv::Mat> back = DecodeMultiviewFrame(rig, m);
    ASSERT_EQ(back.size(), cams.size());
    for (size_t c = 0; c < cams.size(); ++c) {
      if (codec == FrameCodec::kJpeg) {
        EXPECT_GT(cv::PSNR(cams[c], back[c]), 30.0) << c;
      } else {
        EXPECT_EQ(cv::norm(cams[c], back[c], cv::NORM_INF), 0.0) << FrameCodecName(codec) << " camera " << c;
      }
    }
  }
}

TEST(FrameCodec, BrokenPartsAreNamed) {
  const Rig rig = SmallRig();
  FrameMessage m = EncodeMultiviewFrame(rig, Images(rig), 3, 0, FrameCodingOptions());
  auto error = [&](const FrameMessage& x) {
    try {
      DecodeMultiviewFrame(rig, x);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  FrameMessage missing = m;
  missing.parts.pop_back();
  EXPECT_NE(error(missing).find("no image for camera"), std::string::npos);
  FrameMessage twice = m;
  twice.parts[1].camera = 0;
  EXPECT_NE(error(twice).find("sent twice"), std::string::npos);
  FrameMessage junk = m;
  junk.parts[2].bytes = "not a jpeg";
  EXPECT_NE(error(junk).find("does not decode"), std::string::npos);
  FrameMessage beyond = m;
  beyond.parts[0].camera = 7;
  EXPECT_NE(error(beyond).find("rig small has 3"), std::string::npos);
  FrameMessage raw = EncodeMultiviewFrame(rig, Images(rig), 4, 0, FrameCodingOptions{FrameCodec::kRaw, 90});
  raw.parts[0].bytes.resize(10);
  EXPECT_NE(error(raw).find("raw part is 10 bytes"), std::string::npos);
}

}  // namespace
}  // namespace lfd
