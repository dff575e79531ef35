#include "lfd/display/placement.h"

#include <algorithm>
#include <cmath>

namespace lfd {

Sim3d DisplayFromWorld(const RegionOfInterest& roi, const Display& display, double behind_screen_fraction,
                       double pitch_deg) {
  const Eigen::Vector3d& e = roi.extents;
  const double scale = std::min({display.screen_width_mm() / e.x(), display.screen_height_mm() / e.y(),
                                 display.depth_budget_mm() / e.z()});
  const Eigen::Vector3d target(0.0, 0.0, -behind_screen_fraction * display.comfortable_back_mm());
  const Eigen::Quaterniond pitch(Eigen::AngleAxisd(pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  return Sim3d(scale, pitch, target - scale * (pitch * roi.centre));
}

}  // namespace lfd
