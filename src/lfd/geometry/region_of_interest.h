#pragma once

#include <Eigen/Core>

namespace lfd {

// The part of the world to be shown on the display (thesis 2.7.1 eqs. 2.7–2.8, Figure 2.8):
// an axis-aligned box in world units.
struct RegionOfInterest {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d extents = Eigen::Vector3d::Ones();  // full sizes along x, y, z
};

}  // namespace lfd
