#include "lfd/emulate/blur_model.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"

namespace lfd {

void BlurModelOptions::Check() const {
  LFD_REQUIRE(levels >= 2 && levels <= 256, "blur model: levels must be 2…256, got {}", levels);
}

cv::Mat ApplyDepthBlur(const cv::Mat& view, const cv::Mat& depth, const Display& display,
                       const BlurModelOptions& options) {
  options.Check();
  LFD_REQUIRE(view.type() == CV_8UC3 && depth.type() == CV_32FC1 && view.size() == depth.size(),
              "blur model: expected a colour view and a float depth map of the same size, got {}×{} and {}×{}",
              view.cols, view.rows, depth.cols, depth.rows);
  const double pixel_mm = display.screen_width_mm() / view.cols;
  // σ per pixel, in view pixels.
  cv::Mat sigma(view.size(), CV_64F);
  double max_finite = 0.0;
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const float z = depth.at<float>(y, x);
      if (std::isfinite(z)) max_finite = std::max(max_finite, std::abs(static_cast<double>(z)));
    }
  }
  double sigma_max = 0.0;
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      float z = depth.at<float>(y, x);
      if (std::isnan(z)) z = 0.0f;
      const double zz = std::isinf(z) ? max_finite : std::abs(static_cast<double>(z));
      const double s = display.SpatialResolutionMm(zz) / pixel_mm / 2.354820045;
      sigma.at<double>(y, x) = s;
      sigma_max = std::max(sigma_max, s);
    }
  }
  // Blurred copies at σ levels 0 … σ_max (level 0: the view itself), interpolated per pixel.
  std::vector<cv::Mat> blurred(static_cast<size_t>(options.levels));
  std::vector<double> level_sigma(static_cast<size_t>(options.levels));
  cv::Mat view_f;
  view.convertTo(view_f, CV_32FC3);
  for (int l = 0; l < options.levels; ++l) {
    const double s = sigma_max * l / (options.levels - 1);
    level_sigma[static_cast<size_t>(l)] = s;
    if (s < 0.05) {
      blurred[static_cast<size_t>(l)] = view_f;
      continue;
    }
    const int radius = static_cast<int>(std::ceil(3.0 * s));
    if (options.horizontal_only) {
      cv::GaussianBlur(view_f, blurred[static_cast<size_t>(l)], cv::Size(2 * radius + 1, 1), s, 0.01, cv::BORDER_REPLICATE);
    } else {
      cv::GaussianBlur(view_f, blurred[static_cast<size_t>(l)], cv::Size(2 * radius + 1, 2 * radius + 1), s, s,
                       cv::BORDER_REPLICATE);
    }
  }
  cv::Mat out(view.size(), CV_8UC3);
  for (int y = 0; y < view.rows; ++y) {
    for (int x = 0; x < view.cols; ++x) {
      const double s = sigma.at<double>(y, x);
      const double t = sigma_max > 0 ? s / sigma_max * (options.levels - 1) : 0.0;
      const int l0 = std::min(static_cast<int>(t), options.levels - 2);
      const double a = std::clamp(t - l0, 0.0, 1.0);
      const cv::Vec3f c = (1 - a) * blurred[static_cast<size_t>(l0)].at<cv::Vec3f>(y, x) +
                          a * blurred[static_cast<size_t>(l0 + 1)].at<cv::Vec3f>(y, x);
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
                                          cv::saturate_cast<uint8_t>(c[2]));
    }
  }
  return out;
}

}  // namespace lfd
