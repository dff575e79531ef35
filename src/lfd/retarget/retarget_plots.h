#pragma once
// Pictures of retargeting (docs/retargeting.md, `lfd retarget analyze --plots-out`): the
// mapping curves (scene depth → display depth) and depth histograms before and after, as in
// thesis Figure 4.8 (screen plane red, the display's comfortable limits green).

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/retarget/retarget_function.h"

namespace lfd {

struct NamedRetarget {
  std::string name;
  DepthRetarget retarget;
};

// Placed z (x axis) against display z (y axis), one coloured curve per function, the
// saliency clusters shaded by stiffness when given.
cv::Mat PlotRetargetCurves(const RetargetRanges& ranges, const std::vector<NamedRetarget>& curves,
                           const DepthSaliency* saliency = nullptr);

// One histogram row per panel: the scene's depth histogram over its placed range, then the
// same surface pixels after each function, over the display's depth (screen at 0).
cv::Mat PlotDepthHistograms(const RetargetRanges& ranges, const DepthSaliency& saliency,
                            const std::vector<NamedRetarget>& after);

}  // namespace lfd
