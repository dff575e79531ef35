#include "lfd/emulate/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lfd/util/error.h"

namespace lfd {
namespace {

cv::Mat Pattern() {
  cv::Mat m(64, 80, CV_8UC3);
  cv::randu(m, 20, 200);
  return m;
}

TEST(Metrics, IdenticalAndOffsetImages) {
  const cv::Mat a = Pattern();
  const ImageMetrics same = CompareImages(a, a);
  EXPECT_EQ(same.psnr_db, 999.0);
  EXPECT_NEAR(same.ssim, 1.0, 1e-9);
  EXPECT_EQ(same.rmse, 0.0);
  const cv::Mat b = a + cv::Scalar(10, 10, 10);
  const ImageMetrics off = CompareImages(a, b);
  EXPECT_NEAR(off.rmse, 10.0, 1e-9);
  EXPECT_NEAR(off.psnr_db, 10 * std::log10(255.0 * 255.0 / 100.0), 1e-9);
  EXPECT_LT(off.ssim, 1.0);
}

TEST(Metrics, MaskSelectsTheEvaluatedPixels) {
  const cv::Mat a = Pattern();
  cv::Mat b = a.clone();
  b(cv::Rect(0, 0, 40, 64)) += cv::Scalar(30, 30, 30);
  cv::Mat right(64, 80, CV_8UC1, cv::Scalar(0));
  right(cv::Rect(50, 0, 30, 64)).setTo(255);
  const ImageMetrics m = CompareImages(a, b, right);
  EXPECT_EQ(m.rmse, 0.0);
  EXPECT_EQ(m.psnr_db, 999.0);
  EXPECT_GT(CompareImages(a, b).rmse, 10.0);
}

TEST(Metrics, BadInput) {
  const cv::Mat a = Pattern();
  EXPECT_THROW(CompareImages(a, cv::Mat(10, 10, CV_8UC3)), InputError);
  EXPECT_THROW(CompareImages(a, a, cv::Mat(64, 80, CV_8UC1, cv::Scalar(0))), InputError);
  EXPECT_THROW(CompareImages(a, a, cv::Mat(5, 5, CV_8UC1, cv::Scalar(1))), InputError);
  EXPECT_THROW(CompareImages(cv::Mat(), a), InputError);
}

}  // namespace
}  // namespace lfd
