#include "lfd/lightfield/stereo_metrics.h"

#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "lfd/util/error.h"
#include "lfd/util/image_io.h"

namespace lfd {

ErrorRates CompareDisparity(const cv::Mat& estimate, const cv::Mat& truth, double threshold, const cv::Mat& mask) {
  LFD_REQUIRE(estimate.type() == CV_32F && truth.type() == CV_32F && estimate.size() == truth.size(),
              "disparity comparison: expected two CV_32F images of one size, got {}×{} and {}×{}", estimate.cols,
              estimate.rows, truth.cols, truth.rows);
  LFD_REQUIRE(mask.empty() || (mask.type() == CV_8U && mask.size() == truth.size()),
              "disparity comparison: the mask must be 8-bit and {}×{}", truth.cols, truth.rows);
  ErrorRates r;
  int64_t bad = 0;
  double sum = 0, sum2 = 0;
  for (int y = 0; y < truth.rows; ++y) {
    const float* e = estimate.ptr<float>(y);
    const float* t = truth.ptr<float>(y);
    const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(y);
    for (int x = 0; x < truth.cols; ++x) {
      if ((m && !m[x]) || !std::isfinite(t[x])) continue;
      ++r.pixels;
      if (!std::isfinite(e[x])) {
        ++bad;
        continue;
      }
      const double d = std::abs(static_cast<double>(e[x]) - t[x]);
      if (d > threshold) ++bad;
      sum += d;
      sum2 += d * d;
    }
  }
  if (r.pixels > 0) {
    r.bad_fraction = static_cast<double>(bad) / r.pixels;
    r.mean_abs_error = sum / r.pixels;
    r.mse = sum2 / r.pixels;
  }
  return r;
}

double MiddleburyBadPixels(const std::filesystem::path& scene_folder, const std::filesystem::path& result_png,
                           int scale, const std::string& mask_name, double threshold) {
  LFD_REQUIRE(scale >= 1, "Middlebury evaluation: disparity scale {} must be ≥ 1", scale);
  const cv::Mat truth = ReadImage(scene_folder / "groundtruth.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat mask = ReadImage(scene_folder / mask_name, cv::IMREAD_GRAYSCALE);
  const cv::Mat result = ReadImage(result_png, cv::IMREAD_GRAYSCALE);
  for (const auto& [image, file] : {std::pair{&mask, scene_folder / mask_name}, std::pair{&result, result_png}}) {
    LFD_REQUIRE(image->size() == truth.size(), "{}: {}×{}, expected the ground truth's {}×{}", file.string(),
                image->cols, image->rows, truth.cols, truth.rows);
  }
  int64_t n = 0, bad = 0;
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      if (mask.at<uint8_t>(y, x) != 255) continue;
      ++n;
      // Exactly the evaluation's rule, in the stored integer units.
      if (std::abs(static_cast<int>(result.at<uint8_t>(y, x)) - truth.at<uint8_t>(y, x)) > threshold * scale) ++bad;
    }
  }
  return n > 0 ? static_cast<double>(bad) / n : 0.0;
}

}  // namespace lfd
