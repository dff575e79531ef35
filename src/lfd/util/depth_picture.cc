#include "lfd/util/depth_picture.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"

namespace lfd {

cv::Mat DepthPicture(const cv::Mat& depth, double near, double far) {
  LFD_REQUIRE(depth.type() == CV_32F, "depth picture: expected a CV_32F depth map");
  LFD_REQUIRE(std::isfinite(near) && std::isfinite(far) && near != far, "depth picture: empty range {} … {}", near, far);
  cv::Mat index(depth.size(), CV_8U), invalid(depth.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const float z = depth.at<float>(y, x);
      if (!std::isfinite(z)) {
        invalid.at<uint8_t>(y, x) = 255;
        index.at<uint8_t>(y, x) = 0;
        continue;
      }
      // Turbo runs blue (0) → red (255): far → near.
      index.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(255.0 * std::clamp((z - far) / (near - far), 0.0, 1.0)));
    }
  }
  cv::Mat picture;
  cv::applyColorMap(index, picture, cv::COLORMAP_TURBO);
  picture.setTo(cv::Scalar(0, 0, 0), invalid);
  return picture;
}

}  // namespace lfd
