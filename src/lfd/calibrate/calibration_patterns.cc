#include "lfd/calibrate/calibration_patterns.h"

#include <algorithm>
#include <cmath>

#include "lfd/util/error.h"

namespace lfd {

void PatternOptions::Check() const {
  LFD_REQUIRE(square_px >= 8 && square_px <= 400, "patterns: square_px {}; expected 8…400", square_px);
  LFD_REQUIRE(margin_px >= 0 && margin_px <= 400, "patterns: margin_px {}; expected 0…400", margin_px);
  LFD_REQUIRE(min_squares >= 3, "patterns: min_squares {}; expected ≥ 3", min_squares);
}

std::vector<cv::Point2f> CheckerboardLayout::Corners() const {
  std::vector<cv::Point2f> corners;
  for (int j = 1; j < squares_y; ++j) {
    for (int i = 1; i < squares_x; ++i) corners.emplace_back(static_cast<float>(x0 + i * square_px), static_cast<float>(y0 + j * square_px));
  }
  return corners;
}

CheckerboardLayout CheckerboardFor(const Display& design, int m, const PatternOptions& o) {
  o.Check();
  const ModuleProjection& p = design.module(m);
  const int w = p.width(), h = p.height();
  const double hw = design.screen_width_mm() / 2;
  // A column lands directly where its central ray meets the screen plane within ±W/2.
  std::vector<bool> direct(static_cast<size_t>(w));
  for (int u = 0; u < w; ++u) {
    const Eigen::Vector3d d = p.DirectionOfPixel(Eigen::Vector2d(u + 0.5, h / 2.0));
    const double t = -p.centre().z() / d.z();
    direct[static_cast<size_t>(u)] = d.z() > 0 && std::abs(p.centre().x() + t * d.x()) < hw;
  }
  int best_begin = 0, best_end = 0;
  for (int u = 0; u < w;) {
    if (!direct[static_cast<size_t>(u)]) {
      ++u;
      continue;
    }
    int e = u;
    while (e < w && direct[static_cast<size_t>(e)]) ++e;
    if (e - u > best_end - best_begin) best_begin = u, best_end = e;
    u = e;
  }
  CheckerboardLayout l;
  l.square_px = o.square_px;
  l.first_column = best_begin + o.margin_px;
  l.last_column = best_end - o.margin_px;
  l.squares_x = std::max(0, (l.last_column - l.first_column) / o.square_px);
  l.squares_y = std::max(0, (h - 2 * o.margin_px) / o.square_px);
  l.x0 = l.first_column + (l.last_column - l.first_column - l.squares_x * o.square_px) / 2;
  l.y0 = (h - l.squares_y * o.square_px) / 2;
  return l;
}

cv::Mat CheckerboardImage(const CheckerboardLayout& l, int width, int height) {
  cv::Mat image(height, width, CV_8UC1, cv::Scalar(0));
  for (int j = 0; j < l.squares_y; ++j) {
    for (int i = 0; i < l.squares_x; ++i) {
      if ((i + j) % 2 == 0) continue;
      image(cv::Rect(l.x0 + i * l.square_px, l.y0 + j * l.square_px, l.square_px, l.square_px)).setTo(255);
    }
  }
  // A white frame one square wide around the board (its outer squares need a contrasting border).
  if (l.squares_x > 0 && l.squares_y > 0) {
    cv::Mat frame(height, width, CV_8UC1, cv::Scalar(0));
    const cv::Rect board(l.x0, l.y0, l.squares_x * l.square_px, l.squares_y * l.square_px);
    const cv::Rect outer = (board + cv::Size(l.square_px, l.square_px)) - cv::Point(l.square_px / 2, l.square_px / 2);
    frame(outer & cv::Rect(0, 0, width, height)).setTo(255);
    frame(board).setTo(0);
    image |= frame;
  }
  return image;
}

cv::Mat MirrorPatternImage(int width, int height) {
  cv::Mat image(height, width, CV_8UC1, cv::Scalar(128));
  image(cv::Rect(0, 0, width / 8, height / 6)).setTo(0);
  return image;
}

}  // namespace lfd
