#pragma once
// Image metrics (OpenCV's quality module): PSNR, SSIM and RMSE of 8-bit images, averaged over
// the colour channels, optionally inside a mask.

#include <opencv2/core.hpp>

#include "lfd/util/psnr.h"  // PsnrFromMse

namespace lfd {

struct ImageMetrics {
  double psnr_db = 0.0;  // capped at 999 for identical images (JSON has no infinity)
  double ssim = 0.0;
  double rmse = 0.0;     // in 8-bit levels
};

// a, b: same size and type (CV_8UC1 or CV_8UC3). mask: empty, or CV_8UC1 of the same size
// (non-zero = evaluated). Throws InputError on mismatched sizes or an empty mask. ssim = false
// skips SSIM (left 0), the slow part (about 0.5 s per 1066×600 pair on two cores).
ImageMetrics CompareImages(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = cv::Mat(), bool ssim = true);

}  // namespace lfd
