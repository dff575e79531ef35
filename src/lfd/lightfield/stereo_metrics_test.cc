#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "lfd/lightfield/camera_depth.h"
#include "lfd/lightfield/stereo_metrics.h"

#include <opencv2/core.hpp>
#include "lfd/util/error.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

std::filesystem::path SharedData() {
  const char* env = std::getenv("LFD_SHARED_DATA");
  return env ? env : LFD_SHARED_DATA;
}

TEST(StereoMetrics, ReproducesThePublishedMiddleburyFiguresOfAlg117) {
  const std::filesystem::path root = SharedData() / "middlebury";
  LFD_REQUIRE_TEST_DATA(root);
  struct Row {
    const char* scene;
    int scale;
    double published[3][3];  // per threshold 0.5, 1, 2: nonocc, all, disc (percent)
  };
  // ../shared/data/README.md, the evaluation's table for PatchMatch Stereo (alg117).
  const Row rows[] = {
      {"tsukuba", 16, {{14.97, 15.36, 20.29}, {2.09, 2.33, 9.31}, {1.77, 1.92, 7.85}}},
      {"venus", 8, {{1.00, 1.34, 7.75}, {0.21, 0.39, 2.62}, {0.12, 0.20, 1.72}}},
      {"teddy", 4, {{5.66, 11.83, 16.54}, {2.99, 8.16, 9.62}, {1.80, 5.36, 5.99}}},
      {"cones", 4, {{3.80, 10.16, 10.16}, {2.47, 7.80, 7.11}, {1.99, 6.17, 5.93}}}};
  const double thresholds[3] = {0.5, 1.0, 2.0};
  const char* masks[3] = {"nonocc.png", "all.png", "disc.png"};
  for (const Row& r : rows) {
    for (int t = 0; t < 3; ++t) {
      for (int m = 0; m < 3; ++m) {
        const double bad = 100.0 * MiddleburyBadPixels(root / r.scene, root / r.scene / "alg117.png", r.scale, masks[m],
                                                       thresholds[t]);
        // The table rounds to two decimals.
        EXPECT_NEAR(bad, r.published[t][m], 0.005 + 1e-9)
            << r.scene << " t = " << thresholds[t] << " " << masks[m] << ": " << bad;
      }
    }
  }
}

TEST(StereoMetrics, BadRatesCountMaskedFinitePixels) {
  cv::Mat truth(2, 3, CV_32F, cv::Scalar(1.0f)), estimate(2, 3, CV_32F, cv::Scalar(1.0f));
  estimate.at<float>(0, 0) = 1.5f;                                        // bad at 0.3
  estimate.at<float>(0, 1) = std::numeric_limits<float>::quiet_NaN();     // bad: no estimate
  truth.at<float>(1, 2) = std::numeric_limits<float>::infinity();         // not evaluated
  const ErrorRates r = CompareDisparity(estimate, truth, 0.3);
  EXPECT_EQ(r.pixels, 5);
  EXPECT_DOUBLE_EQ(r.bad_fraction, 2.0 / 5);
  cv::Mat mask(2, 3, CV_8U, cv::Scalar(255));
  mask.at<uint8_t>(0, 1) = 0;
  EXPECT_DOUBLE_EQ(CompareDisparity(estimate, truth, 0.3, mask).bad_fraction, 1.0 / 4);
  EXPECT_THROW(CompareDisparity(estimate, cv::Mat(3, 3, CV_32F), 0.3), InputError);
  EXPECT_THROW(MiddleburyBadPixels("/nonexistent", "/nonexistent/x.png", 4, "all.png", 1.0), InputError);
}

}  // namespace
}  // namespace lfd

namespace lfd {
namespace {

TEST(StereoMetrics, SweepOnHciRowsBeatsChanceAndTheTruthIsTopDown) {
  const std::filesystem::path root = SharedData() / "hci";
  LFD_REQUIRE_TEST_DATA(root);
  const HciRow row = LoadHciRow(root / "backgammon");
  const cv::Mat d = SweepHciCentre(row, HciSweepOptions(2));  // the study's coarse-to-fine setting
  cv::Mat flipped;
  cv::flip(row.truth, flipped, 0);
  const ErrorRates r = CompareDisparity(d, row.truth, 0.3);
  const ErrorRates wrong = CompareDisparity(d, flipped, 0.3);
  std::printf("backgammon: bad pixels at 0.3: %.1f%% (against the truth flipped: %.1f%%), at 0.07: %.1f%%\n",
              100 * r.bad_fraction, 100 * wrong.bad_fraction, 100 * CompareDisparity(d, row.truth, 0.07).bad_fraction);
  EXPECT_LT(r.bad_fraction, 0.10);  // 3.2% when written; StereoSGBM on the centre pair: 33%
  EXPECT_GT(wrong.bad_fraction, 0.5);
  EXPECT_THROW(LoadHciRow(root / "no-such-scene"), InputError);
}

}  // namespace
}  // namespace lfd
