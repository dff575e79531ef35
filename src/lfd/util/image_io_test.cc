#include "lfd/util/image_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/core.hpp>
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

size_t OpenCvTempFiles() {
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path())) {
    n += e.path().filename().string().rfind("__opencv_temp", 0) == 0;
  }
  return n;
}

// PFM is read from memory by lfd itself: OpenCV's decoder went through a temporary file that
// it left behind whenever the file was malformed.
TEST(ImageIo, PfmIsReadExactlyAndBrokenOnesLeaveNoTemporaryFiles) {
  cv::Mat depth(5, 7, CV_32FC1);
  cv::randu(depth, -1000.0, 1000.0);
  const cv::Mat back = DecodeImage(Bytes(depth, ".pfm"), "d.pfm", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_32FC1);
  EXPECT_EQ(cv::norm(back, depth, cv::NORM_INF), 0.0);
  cv::Mat colour(3, 4, CV_32FC3);
  cv::randu(colour, 0.0, 1.0);
  const cv::Mat colour_back = DecodeImage(Bytes(colour, ".pfm"), "c.pfm", cv::IMREAD_UNCHANGED);
  cv::Mat opencv;
  {
    std::vector<uchar> b;
    cv::imencode(".pfm", colour, b);
    opencv = cv::imdecode(b, cv::IMREAD_UNCHANGED);  // a well-formed file: OpenCV removes its temporary file
  }
  ASSERT_EQ(colour_back.type(), CV_32FC3);
  EXPECT_EQ(cv::norm(colour_back, opencv, cv::NORM_INF), 0.0);  // channel order as OpenCV's
  EXPECT_EQ(cv::norm(colour_back, colour, cv::NORM_INF), 0.0);
  // A big-endian file (positive scale), written by hand: 2 × 1, rows bottom to top.
  const std::string be = std::string("Pf\n2 1\n1.0\n") + std::string("\x3f\x80\x00\x00\x40\x00\x00\x00", 8);
  const cv::Mat two = DecodeImage(be, "be.pfm", cv::IMREAD_UNCHANGED);
  EXPECT_EQ(two.at<float>(0, 0), 1.0f);
  EXPECT_EQ(two.at<float>(0, 1), 2.0f);
  const size_t before = OpenCvTempFiles();
  auto error = [](const std::string& bytes) {
    return testing::InputErrorMessage([&] { DecodeImage(bytes, "x.pfm", cv::IMREAD_UNCHANGED); });
  };
  EXPECT_THAT(error("Pf\n4 4\n-1\n" + std::string(10, 'x')), HasSubstr("x.pfm: PFM data truncated"));
  EXPECT_THAT(error("Pf\n4 4\nnan\n" + std::string(64, 'x')), HasSubstr("PFM scale \"nan\""));
  EXPECT_THAT(error("Pf\n4 4\n0\n" + std::string(64, 'x')), HasSubstr("non-zero"));
  EXPECT_THAT(error("Pf\n0 4\n-1\n"), HasSubstr("x.pfm"));
  EXPECT_THAT(error("Pf\n4 4\n-1"), HasSubstr("x.pfm"));
  EXPECT_EQ(OpenCvTempFiles(), before);
}

}  // namespace
}  // namespace lfd
