#include "lfd/util/psnr.h"

#include <algorithm>
#include <cmath>

#include "lfd/util/error.h"

namespace lfd {

double PsnrFromMse(double mse) { return mse > 0 ? std::min(999.0, 10.0 * std::log10(255.0 * 255.0 / mse)) : 999.0; }

SquaredError SumSquaredError(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  LFD_REQUIRE(a.size() == b.size() && a.type() == b.type() && a.depth() == CV_8U,
              "PSNR: images of {}×{}×{} and {}×{}×{}; expected two 8-bit images of one size", a.cols, a.rows,
              a.channels(), b.cols, b.rows, b.channels());
  SquaredError e;
  if (mask.empty()) {
    e.sum = cv::norm(a, b, cv::NORM_L2SQR);
    e.count = static_cast<double>(a.total()) * a.channels();
    return e;
  }
  LFD_REQUIRE(mask.size() == a.size() && mask.type() == CV_8UC1, "PSNR: the mask must be one 8-bit channel of {}×{}",
              a.cols, a.rows);
  e.sum = cv::norm(a, b, cv::NORM_L2SQR, mask);
  e.count = static_cast<double>(cv::countNonZero(mask)) * a.channels();
  return e;
}

}  // namespace lfd
