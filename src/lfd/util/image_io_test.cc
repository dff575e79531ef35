#include "lfd/util/image_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

std::string Bytes(const cv::Mat& image, const char* ext) {
  std::vector<uchar> b;
  cv::imencode(ext, image, b);
  return std::string(b.begin(), b.end());
}

TEST(ImageIo, DecodesTheFormatsLfdReads) {
  const cv::Mat colour(9, 13, CV_8UC3, cv::Scalar(10, 20, 30));
  for (const char* ext : {".png", ".jpg", ".bmp", ".ppm"}) {
    const cv::Mat back = DecodeImage(Bytes(colour, ext), ext, cv::IMREAD_COLOR);
    EXPECT_EQ(back.size(), colour.size()) << ext;
  }
  const cv::Mat depth(5, 7, CV_32FC1, cv::Scalar(1.5f));
  EXPECT_EQ(DecodeImage(Bytes(depth, ".pfm"), "d.pfm", cv::IMREAD_UNCHANGED).size(), depth.size());
}

TEST(ImageIo, GarbageAndOversizedHeadersAreRefusedBeforeDecoding) {
  auto error = [](const std::string& bytes) {
    return testing::InputErrorMessage([&] { DecodeImage(bytes, "x.img", cv::IMREAD_UNCHANGED); });
  };
  EXPECT_THAT(error(""), HasSubstr("x.img: empty file"));
  EXPECT_THAT(error("hello, not an image"), HasSubstr("not a PNG, JPEG, PFM, PPM/PGM or BMP"));
  EXPECT_THAT(error(std::string("DICM\0\0\0\0", 8)), HasSubstr("not a PNG"));
  EXPECT_THAT(error("P5\x89PNG"), HasSubstr("not a PNG"));  // magic not followed by white space
  EXPECT_THAT(error("Pf\n944422 944\n-1\n"), HasSubstr("declares a 944422×944 image"));
  EXPECT_THAT(error("Pf\n0942://2\n909422\n"), HasSubstr("malformed image header"));
  EXPECT_THAT(error("P6\n# a comment 99999999\n20000 20000\n255\n"), HasSubstr("declares a 20000×20000"));
  // A PNG whose IHDR declares 60000 × 60000.
  const std::string small = Bytes(cv::Mat(4, 4, CV_8UC3, cv::Scalar(0)), ".png");
  std::string png = small;
  for (int i : {16, 20}) {
    png[i] = 0, png[i + 1] = 0, png[i + 2] = char(0xea), png[i + 3] = char(0x60);
  }
  EXPECT_THAT(error(png), HasSubstr("declares a 60000×60000"));
  // A truncated but plausible file is OpenCV's to refuse, still as an InputError.
  EXPECT_THAT(error(small.substr(0, 30)), HasSubstr("not a readable image"));
}

}  // namespace
}  // namespace lfd
