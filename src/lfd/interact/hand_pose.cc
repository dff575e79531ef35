#include "lfd/interact/hand_pose.h"

#include <Eigen/Geometry>

namespace lfd {

Eigen::Matrix3d HandBasis(const Eigen::Vector3d& direction, const Eigen::Vector3d& palm_normal) {
  const Eigen::Vector3d d = direction.normalized();
  const Eigen::Vector3d n = (palm_normal - palm_normal.dot(d) * d).normalized();
  Eigen::Matrix3d b;
  b.col(0) = d;
  b.col(1) = n;
  b.col(2) = d.cross(n);
  return b;
}

Eigen::Vector3d RotationBetween(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to) {
  const Eigen::AngleAxisd aa(to * from.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace lfd
