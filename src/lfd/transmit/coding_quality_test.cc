#include "lfd/transmit/coding_quality.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/transmit/capture_coding.h"
#include "lfd/transmit/rate_distortion.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

TEST(CodingQuality, PackedUsedPixelsAreWhereThePackedFrameHoldsReadPixels) {
  UsageMasks masks;
  masks.masks = {cv::Mat::zeros(10, 20, CV_8U), cv::Mat::zeros(10, 20, CV_8U)};
  masks.masks[1](cv::Rect(5, 2, 4, 6)).setTo(255);
  masks.masks[0].at<uint8_t>(3, 7) = 255;
  masks.masks[0].at<uint8_t>(5, 9) = 255;
  // Camera images whose read pixels are white and the rest black: packed, the used pixels are
  // exactly the white ones that came from read pixels.
  std::vector<cv::Mat> cameras;
  for (const cv::Mat& m : masks.masks) {
    cv::Mat bgr;
    cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
    cameras.push_back(bgr);
  }
  for (PackMode mode : {PackMode::kMask, PackMode::kBoundingBox}) {
    const PackLayout layout = MakePackLayout(masks, mode);
    const cv::Mat used = PackedUsedPixels(layout, masks);
    EXPECT_EQ(cv::countNonZero(used), 2 + 24);
    cv::Mat packed_grey;
    cv::extractChannel(PackFrame(layout, masks, cameras), packed_grey, 0);
    cv::Mat read_and_white;
    cv::bitwise_and(packed_grey, used, read_and_white);
    EXPECT_EQ(cv::countNonZero(read_and_white), 2 + 24);
  }
}

TEST(FramePacking, MaskModeFillsUnreadPixelsFromTheNearestReadPixelOfTheirRow) {
  UsageMasks masks;
  masks.masks = {cv::Mat::zeros(4, 8, CV_8U)};
  masks.masks[0].at<uint8_t>(1, 2) = 255;
  masks.masks[0].at<uint8_t>(1, 6) = 255;
  masks.masks[0].at<uint8_t>(2, 3) = 255;
  cv::Mat camera(4, 8, CV_8UC3, cv::Scalar(0, 0, 0));
  camera.at<cv::Vec3b>(1, 2) = cv::Vec3b(10, 10, 10);
  camera.at<cv::Vec3b>(1, 6) = cv::Vec3b(60, 60, 60);
  camera.at<cv::Vec3b>(2, 3) = cv::Vec3b(30, 30, 30);
  const PackLayout layout = MakePackLayout(masks, PackMode::kMask);
  const std::vector<cv::Mat> back = UnpackFrame(layout, PackFrame(layout, masks, {camera}));
  // The box is columns 2…6, rows 1…2; row 1: 10 10 | 60 60 60 (the gap split at its middle).
  const cv::Mat& b = back[0];
  EXPECT_EQ(b.at<cv::Vec3b>(1, 3)[0], 10);
  EXPECT_EQ(b.at<cv::Vec3b>(1, 4)[0], 60);
  EXPECT_EQ(b.at<cv::Vec3b>(1, 5)[0], 60);
  for (int x = 2; x <= 6; ++x) EXPECT_EQ(b.at<cv::Vec3b>(2, x)[0], 30) << x;
  // Regions start on even packed rows and columns (4:2:0 chroma blocks never straddle two).
  for (const PackLayout::Region& r : layout.regions) {
    EXPECT_EQ(r.packed_x % 2, 0);
    EXPECT_EQ(r.packed_y % 2, 0);
  }
}

TEST(CodingQuality, SpreadFramesIncludeTheFirstAndStayInRange) {
  EXPECT_EQ(SpreadFrames(0, 50, 5), (std::vector<int>{0, 10, 20, 30, 40}));
  EXPECT_EQ(SpreadFrames(3, 5, 5), (std::vector<int>{3, 4}));
  EXPECT_EQ(SpreadFrames(7, 8, 1), (std::vector<int>{7}));
  EXPECT_THROW(SpreadFrames(5, 5, 1), InputError);
}

TEST(CodingQuality, BjontegaardDeltaRateOfAKnownShift) {
  RateCurve reference{"reference", {}}, half{"half", {}};
  for (int i = 0; i < 5; ++i) {
    const double psnr = 30 + 2.0 * i, bytes = 1000 * std::pow(2.0, i);
    reference.points.push_back({0, bytes, 0, psnr});
    half.points.push_back({0, bytes / 2, 0, psnr});
  }
  EXPECT_NEAR(*BjontegaardDeltaRate(half, reference), -50.0, 1e-6);
  EXPECT_NEAR(*BjontegaardDeltaRate(reference, half), 100.0, 1e-6);
  RateCurve apart{"apart", {{0, 10, 0, 50}, {0, 20, 0, 55}}};
  EXPECT_FALSE(BjontegaardDeltaRate(apart, reference).has_value());
}

// A small capture end to end: the honest figures sit below the whole-frame PSNR, the
// end-to-end PSNR of a lossless path is exact, and the reduced stream saves bitrate.
class SmallCapture : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    LinearRigOptions o;
    o.count = 6;
    o.width = 128;
    o.height = 96;
    const Scene scene = MakeBuiltinScene("default");
    WriteRigCapture(scene, PlaceRigOnObserverLine(MakeLinearRig("small", o), scene, display_), 6, dir_ / "cap");
    capture_ = OpenCapture(dir_ / "cap");
  }
  Display display_ = DisplayFromJson(JsonValue::Parse(R"({"name": "small", "screen": {"width_mm": 160, "height_mm": 90},
      "modules": {"generate": {"count": 8, "resolution": [96, 54], "fov_deg": 40, "angular_resolution_deg": 2}},
      "observer": {"distance_mm": 400}})", "small display"));
  CaptureFolder capture_;
};

TEST_F(SmallCapture, EncodeReportsUsedPixelAndEndToEndPsnr) {
  const Sim3d placement = CaptureDisplayFromWorld(capture_, display_);
  H264Options h264;
  h264.crf = 30;
  const CaptureCodingReport r = EncodeCapture(display_, capture_, placement, PackMode::kMask, 0, 6, h264, 2);
  EXPECT_EQ(r.quality_frames, (std::vector<int>{0, 3}));
  EXPECT_GT(r.psnr_used_pixels_db, 20.0);
  EXPECT_GT(r.end_to_end_psnr_db, 20.0);
  // Nearly all of this small capture's packed frame is read: the two figures stay close.
  EXPECT_NEAR(r.coding.psnr_whole_frame_db, r.psnr_used_pixels_db, 2.0);
  // The same frames without loss: converted modules are identical.
  const EndToEndQuality quality({&display_, &capture_.rig, placement});
  const std::vector<cv::Mat> frame = ReadCaptureFrame(capture_, 2);
  EXPECT_EQ(PsnrFromMse(quality.Compare(frame, frame).Mse()), 999.0);
  std::vector<cv::Mat> darker;
  for (const cv::Mat& m : frame) darker.push_back(m * 0.9);
  EXPECT_LT(PsnrFromMse(quality.Compare(frame, darker).Mse()), 40.0);
}

TEST_F(SmallCapture, RateDistortionStudyHasThreeMonotonicCurves) {
  RateDistortionOptions o;
  o.crfs = {22, 30, 38};
  o.quality_frames = 2;
  o.preset = "ultrafast";
  const RateDistortionStudy s =
      StudyRateDistortion(display_, capture_, CaptureDisplayFromWorld(capture_, display_), 0, 6, o);
  ASSERT_EQ(s.curves.size(), 3u);
  for (const RateCurve& c : s.curves) {
    ASSERT_EQ(c.points.size(), 3u) << c.method;
    for (size_t k = 1; k < c.points.size(); ++k) {
      EXPECT_LT(c.points[k].bytes_per_frame, c.points[k - 1].bytes_per_frame) << c.method;
      EXPECT_LT(c.points[k].end_to_end_psnr_db, c.points[k - 1].end_to_end_psnr_db + 0.5) << c.method;
    }
  }
  // The packed stream sends fewer pixels at every CRF.
  for (size_t k = 0; k < 3; ++k) EXPECT_LT(s.curves[0].points[k].bytes_per_frame, s.curves[1].points[k].bytes_per_frame);
  const cv::Mat plot = PlotRateDistortion(s, "small");
  EXPECT_EQ(plot.size(), cv::Size(900, 600));
  const nlohmann::json j = RateDistortionJson(s);
  EXPECT_EQ(j["curves"].size(), 3u);
}

}  // namespace
}  // namespace lfd
