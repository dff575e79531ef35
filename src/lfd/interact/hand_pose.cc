#include "lfd/interact/hand_pose.h"

#include <cmath>

#include <Eigen/Geometry>

namespace lfd {

HandAngles HandAnglesOf(const LeapHand& h) {
  HandAngles a;
  a.pitch = std::atan2(h.direction.y(), -h.direction.z());
  a.yaw = std::atan2(h.direction.x(), -h.direction.z());
  a.roll = std::atan2(h.palm_normal.x(), -h.palm_normal.y());
  return a;
}

Eigen::Matrix3d HandBasis(const LeapHand& h) {
  const Eigen::Vector3d d = h.direction.normalized();
  const Eigen::Vector3d n = (h.palm_normal - h.palm_normal.dot(d) * d).normalized();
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
