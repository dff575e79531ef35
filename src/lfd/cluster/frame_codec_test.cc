#include "lfd/cluster/frame_codec.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <zlib.h>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/util/error.h"
#include "lfd/util/testing.h"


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


// The layout of a whole-cameras message is read as strictly as capture.json: before, a frame
// whose layout had unknown keys and sizes [[1e308,-1]] was rendered (the sizes were never read).
TEST(FrameCodec, AWholeCamerasLayoutIsCheckedAsStrictlyAsCaptureJson) {
  const Rig rig = SmallRig();
  const FrameMessage good = EncodeMultiviewFrame(rig, Images(rig), 3, 0, FrameCodingOptions());
  EXPECT_NO_THROW(CheckMultiviewLayout(rig, good));
  auto error = [&](const std::string& layout) {
    FrameMessage m = good;
    m.layout_json = layout;
    return lfd::testing::InputErrorMessage([&] { DecodeMultiviewFrame(rig, m); });
  };
  const std::string sizes = R"("sizes": [[64, 48], [64, 48], [64, 48]])";
  // The issue's frame: an unknown key, then sizes no camera has.
  EXPECT_NE(error(R"({"kind": "cameras", "rig": "small", "sizes": [[1e308, -1]], "colour": "x"})").find("frame 3 layout: colour"),
            std::string::npos);
  const std::string huge = error(R"({"kind": "cameras", "rig": "small", "sizes": [[1e308, -1], [64, 48], [64, 48]]})");
  EXPECT_NE(huge.find("sizes[0][0]"), std::string::npos) << huge;
  EXPECT_NE(error(R"({"kind": "cameras", "rig": "small", "sizes": [[64, 48]]})").find("3 sizes [width, height], one per camera of rig small"),
            std::string::npos);
  EXPECT_NE(error(R"({"kind": "cameras", "rig": "small", "sizes": [[64, 48], [64.5, 48], [64, 48]]})").find("sizes[1][0]"),
            std::string::npos);
  EXPECT_NE(error(R"({"kind": "cameras", "rig": "small", "sizes": [[64, 48], [64, 48], [32, 48]]})").find("camera cam002 is 32×48 here, rig small says 64×48"),
            std::string::npos);
  EXPECT_NE(error(R"({"kind": "cameras", "rig": 7, )" + sizes + "}").find("rig: expected a string"), std::string::npos);
  EXPECT_NE(error(R"({"kind": "cameras", "rig": "small", "session": "12zz", )" + sizes + "}").find("session"), std::string::npos);
  EXPECT_NE(error(R"({"kind": "packed", "rig": "small", )" + sizes + "}").find("kind"), std::string::npos);
  EXPECT_NE(error("[1, 2]").find("frame 3 layout"), std::string::npos);
  EXPECT_NE(error("").find("frame 3 layout"), std::string::npos);
  // What the front end writes passes, with or without a session.
  FrameMessage with_session = good;
  with_session.layout_json = R"({"kind": "cameras", "rig": "small", "session": "00000000000000a7", )" + sizes + "}";
  EXPECT_EQ(DecodeMultiviewFrame(rig, with_session).size(), 3u);
}

// A PNG's IHDR chunk declaring another size, its CRC made right (so that only the size is wrong).
std::string WithDeclaredSize(std::string png, uint32_t width, uint32_t height) {
  for (int k = 0; k < 4; ++k) {
    png[16 + static_cast<size_t>(k)] = static_cast<char>(width >> (24 - 8 * k));
    png[20 + static_cast<size_t>(k)] = static_cast<char>(height >> (24 - 8 * k));
  }
  const uint32_t crc = static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(png.data() + 12), 17));
  for (int k = 0; k < 4; ++k) png[29 + static_cast<size_t>(k)] = static_cast<char>(crc >> (24 - 8 * k));
  return png;
}

// A PNG part declaring 100000×100000 was a raw OpenCV assertion naming no camera; a damaged
// one made libpng print "libpng error: …" on stderr, a truncated JPEG libjpeg "Premature end of
// JPEG file" (and was shown). Each is now an InputError naming the frame and the camera, and
// the libraries say nothing.
TEST(FrameCodec, DamagedAndOversizedImagePartsAreRefusedByCameraAndTheLibrariesSayNothing) {
  const Rig rig = SmallRig();
  const std::vector<cv::Mat> cams = Images(rig);
  const FrameMessage png = EncodeMultiviewFrame(rig, cams, 4, 0, FrameCodingOptions{FrameCodec::kPng, 90});
  const FrameMessage jpeg = EncodeMultiviewFrame(rig, Images(rig), 5, 0, FrameCodingOptions{FrameCodec::kJpeg, 90});
  auto error = [&](FrameMessage m, size_t part, const std::string& bytes) {
    m.parts[part].bytes = bytes;
    return lfd::testing::InputErrorMessage([&] { DecodeMultiviewFrame(rig, m); });
  };
  ::testing::internal::CaptureStderr();
  const std::string huge = error(png, 1, WithDeclaredSize(png.parts[1].bytes, 100000, 100000));
  const std::string wrong = error(png, 1, WithDeclaredSize(png.parts[1].bytes, 48, 64));
  std::string crc = png.parts[2].bytes;
  crc[crc.size() / 2] ^= 0x55;  // inside IDAT: its CRC no longer holds
  const std::string damaged_png = error(png, 2, crc);
  const std::string cut_png = error(png, 0, png.parts[0].bytes.substr(0, png.parts[0].bytes.size() / 2));
  const std::string cut_jpeg = error(jpeg, 0, jpeg.parts[0].bytes.substr(0, jpeg.parts[0].bytes.size() / 2));
  std::string marker = jpeg.parts[1].bytes;
  marker.insert(marker.size() / 2, "\xff\xd9");  // an EOI in the middle of the data
  const std::string early_end = error(jpeg, 1, marker);
  const std::string bmp = error(png, 0, std::string("BM") + std::string(60, '\0'));
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(huge.find("frame 4: camera cam001 png part declares a 100000×100000 image, expected 64×48"), std::string::npos) << huge;
  EXPECT_NE(wrong.find("camera cam001 png part declares a 48×64 image"), std::string::npos) << wrong;
  EXPECT_NE(damaged_png.find("frame 4: camera cam002 png part does not decode"), std::string::npos) << damaged_png;
  EXPECT_NE(cut_png.find("camera cam000 png part does not decode"), std::string::npos) << cut_png;
  EXPECT_NE(cut_jpeg.find("frame 5: camera cam000 jpeg part is damaged"), std::string::npos) << cut_jpeg;
  EXPECT_NE(early_end.find("camera cam001 jpeg part"), std::string::npos) << early_end;
  EXPECT_NE(bmp.find("camera cam000 png part does not decode: it does not start with PNG's signature"), std::string::npos) << bmp;
  EXPECT_EQ(said, "") << "libpng or libjpeg printed";
  // The same parts unharmed decode exactly (libpng's own reader gives what OpenCV wrote).
  const std::vector<cv::Mat> back = DecodeMultiviewFrame(rig, png);
  for (size_t c = 0; c < cams.size(); ++c) EXPECT_EQ(cv::norm(back[c], cams[c], cv::NORM_INF), 0.0) << c;
}

}  // namespace
}  // namespace lfd
