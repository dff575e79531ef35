#pragma once
// PSNR of 8-bit images, the one place every subsystem takes it from (the emulator's metrics,
// the video coder, the end-to-end transmission quality).

#include <opencv2/core.hpp>

namespace lfd {

// PSNR of 8-bit images from their mean squared error, capped at 999 dB (JSON has no infinity).
double PsnrFromMse(double mse);

// Sum of squared differences of two 8-bit images of the same size and type, over all channels,
// and the number of values summed; only where `mask` (CV_8UC1, same size) is non-zero when
// given. InputError on mismatched images.
struct SquaredError {
  double sum = 0.0;
  double count = 0.0;  // pixels × channels
  double Mse() const { return count > 0 ? sum / count : 0.0; }
  SquaredError& operator+=(const SquaredError& o) {
    sum += o.sum;
    count += o.count;
    return *this;
  }
};
SquaredError SumSquaredError(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = cv::Mat());

}  // namespace lfd
