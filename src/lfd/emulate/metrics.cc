#include "lfd/emulate/metrics.h"

#include <cmath>

#include <opencv2/quality.hpp>

#include "lfd/util/error.h"

namespace lfd {
namespace {

// Mean of a per-pixel quality map over channels, inside the mask.
double MaskedMean(const cv::Mat& map, const cv::Mat& mask) {
  const cv::Scalar m = cv::mean(map, mask);
  double sum = 0;
  for (int c = 0; c < map.channels(); ++c) sum += m[c];
  return sum / map.channels();
}

}  // namespace

ImageMetrics CompareImages(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, bool ssim) {
  LFD_REQUIRE(!a.empty() && !b.empty(), "compare: an image is empty");
  LFD_REQUIRE(a.size() == b.size() && a.type() == b.type(),
              "compare: images differ in size or type ({}×{}×{} vs {}×{}×{}); expected the same", a.cols, a.rows,
              a.channels(), b.cols, b.rows, b.channels());
  LFD_REQUIRE(a.depth() == CV_8U, "compare: expected 8-bit images");
  cv::Mat m;
  if (!mask.empty()) {
    LFD_REQUIRE(mask.size() == a.size(), "compare: the mask is {}×{}, expected {}×{}", mask.cols, mask.rows, a.cols,
                a.rows);
    if (mask.channels() > 1) {
      cv::extractChannel(mask, m, 0);
    } else {
      m = mask;
    }
    m = m != 0;
    LFD_REQUIRE(cv::countNonZero(m) > 0, "compare: the mask selects no pixel");
  }
  cv::Mat mse_map;
  cv::quality::QualityMSE::compute(a, b, mse_map);
  ImageMetrics r;
  const double mse = MaskedMean(mse_map, m);
  r.rmse = std::sqrt(mse);
  r.psnr_db = PsnrFromMse(mse);
  if (ssim) {
    cv::Mat ssim_map;
    cv::quality::QualitySSIM::compute(a, b, ssim_map);
    r.ssim = MaskedMean(ssim_map, m);
  }
  return r;
}

}  // namespace lfd
