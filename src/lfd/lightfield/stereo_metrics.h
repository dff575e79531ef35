#pragma once
// Depth and disparity error measures against ground truth: the bad-pixel rate of the
// Middlebury stereo evaluation (Scharstein & Szeliski) and the HCI 4D light field benchmark
// (Honauer et al. 2016), and the bad-ray rate of all-in-focus conversion against the ray
// tracer's display depth.

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace lfd {

struct ErrorRates {
  int64_t pixels = 0;          // evaluated
  double bad_fraction = 0.0;   // share with |estimate − truth| > threshold
  double mean_abs_error = 0.0;
  double mse = 0.0;
};

// Over the pixels where `mask` (CV_8U) is non-zero (all where empty) and the truth is finite:
// the share whose |estimate − truth| exceeds `threshold` (a non-finite estimate counts as
// bad). Both images CV_32F of one size (InputError otherwise).
ErrorRates CompareDisparity(const cv::Mat& estimate, const cv::Mat& truth, double threshold,
                            const cv::Mat& mask = cv::Mat());

// The Middlebury v2 evaluation of one result: disparities stored ×`scale` in 8-bit PNGs
// (groundtruth.png and the result; 0 in the truth: unknown), over one of the scene's masks
// (nonocc.png, all.png, disc.png; 255 = evaluated): the share of masked pixels with
// |d − gt| / scale > threshold. InputError naming the file when one is missing or mis-sized.
double MiddleburyBadPixels(const std::filesystem::path& scene_folder, const std::filesystem::path& result_png,
                           int scale, const std::string& mask_name, double threshold);

}  // namespace lfd
