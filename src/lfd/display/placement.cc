#include "lfd/display/placement.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lfd {

namespace {

Sim3d Place(const RegionOfInterest& roi, const Display& display, double scale, double behind_screen_fraction,
            double pitch_deg) {
  const Eigen::Vector3d target(0.0, 0.0, -behind_screen_fraction * display.comfortable_back_mm());
  const Eigen::Quaterniond pitch(Eigen::AngleAxisd(pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  return Sim3d(scale, pitch, target - scale * (pitch * roi.centre));
}

double FillScale(const RegionOfInterest& roi, const Display& display) {
  return std::min(display.screen_width_mm() / roi.extents.x(), display.screen_height_mm() / roi.extents.y());
}

}  // namespace

Sim3d DisplayFromWorld(const RegionOfInterest& roi, const Display& display, double behind_screen_fraction,
                       double pitch_deg) {
  const double scale = std::min(FillScale(roi, display), display.depth_budget_mm() / roi.extents.z());
  return Place(roi, display, scale, behind_screen_fraction, pitch_deg);
}

Sim3d PlacedFromWorld(const RegionOfInterest& roi, const Display& display, double behind_screen_fraction,
                      double pitch_deg) {
  return Place(roi, display, FillScale(roi, display), behind_screen_fraction, pitch_deg);
}

std::pair<double, double> RoiDepthRange(const RegionOfInterest& roi, const Sim3d& frame_from_world) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d s((corner & 1) ? 0.5 : -0.5, (corner & 2) ? 0.5 : -0.5, (corner & 4) ? 0.5 : -0.5);
    const double z = (frame_from_world * (roi.centre + roi.extents.cwiseProduct(s))).z();
    lo = std::min(lo, z);
    hi = std::max(hi, z);
  }
  return {lo, hi};
}

}  // namespace lfd
