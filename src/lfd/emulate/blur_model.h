#pragma once
// The analytic display model of thesis 4.3 / 4.6.1 (after Masia et al.): a pinhole view
// blurred per pixel by a kernel whose size is the display's spatial resolution s(z) at that
// pixel's depth (thesis eq. 4.3). The method behind the thesis' Table 4.1; the optical
// emulator (emulator.h) is the physical counterpart.

#include <opencv2/core.hpp>

#include "lfd/display/display.h"

namespace lfd {

struct BlurModelOptions {
  int levels = 16;               // blur levels the per-pixel kernel is interpolated between
  bool horizontal_only = false;  // HPO: blur along x only (the thesis blurs isotropically)
  void Check() const;
};

// view: CV_8UC3 over the screen rectangle (as `lfd scene render-view` writes it); depth: its
// display-space z in mm (CV_32F; +inf background takes the largest blur of the view, NaN is
// treated as the screen plane). The kernel is a Gaussian whose full width at half maximum is
// s(z), converted to view pixels of W / view.cols mm.
cv::Mat ApplyDepthBlur(const cv::Mat& view, const cv::Mat& depth, const Display& display,
                       const BlurModelOptions& options = {});

}  // namespace lfd
