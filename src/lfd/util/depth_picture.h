#pragma once
// Depth maps as pictures: a CV_32F depth (display z, disparity, …) mapped to the turbo colour
// scale between `near` and `far` (near red, far blue); non-finite values black.

#include <opencv2/core.hpp>

namespace lfd {

cv::Mat DepthPicture(const cv::Mat& depth, double near, double far);

}  // namespace lfd
