#pragma once
// What each module projects for calibration (thesis 2.2.2), as module images a real display
// can show: a mirror-detection pattern — the whole viewport at half intensity with a dark notch
// in its top-left corner, so that where a side mirror sends part of the light back onto the
// screen the photograph is twice as bright there, and the notch's image says which way round
// the light arrived — and a checkerboard confined to the columns whose light reaches the screen
// directly (by the design, with a margin), whose inner corners the calibration finds.

#include <vector>

#include <opencv2/core.hpp>

#include "lfd/display/display.h"

namespace lfd {

struct CheckerboardLayout {
  int first_column = 0, last_column = 0;  // the viewport columns the board may use, [first, last)
  int square_px = 50;                     // square size in module pixels
  int squares_x = 0, squares_y = 0;       // squares across and down
  int x0 = 0, y0 = 0;                     // the board's top-left corner in module pixels
  // The inner corners, row by row (OpenCV's order for a (squares_x−1) × (squares_y−1) board),
  // at exact module-pixel positions (lfd's continuous coordinates: pixel i spans [i, i+1)).
  std::vector<cv::Point2f> Corners() const;
  cv::Size InnerCorners() const { return {squares_x - 1, squares_y - 1}; }
};

struct PatternOptions {
  int square_px = 50;    // board square in module pixels
  int margin_px = 60;    // kept clear at the viewport's edges and at the design's mirror boundary
  int min_squares = 4;   // fewer across than this: the module has no board of its own
  void Check() const;
};

// The board for module `m` of the design: the widest run of columns whose design rays reach
// the screen directly, less the margin, centred. squares_x < min_squares when there is none.
CheckerboardLayout CheckerboardFor(const Display& design, int m, const PatternOptions& options);

cv::Mat CheckerboardImage(const CheckerboardLayout& layout, int width, int height);  // CV_8UC1, white squares 255, black 0, outside 0
cv::Mat MirrorPatternImage(int width, int height);  // CV_8UC1: 128 everywhere, the notch 0

}  // namespace lfd
