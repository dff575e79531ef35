#pragma once
// A hand's orientation as the Leap API states it (Leap_JSON.rst; thesis 5.3's wrist rotation):
// pitch about the device's x axis (direction's elevation), yaw about y (direction's azimuth),
// roll about z (the palm normal's tilt), in radians.

#include <Eigen/Core>

#include "lfd/interact/leap_frame.h"

namespace lfd {

struct HandAngles {
  double pitch = 0.0, yaw = 0.0, roll = 0.0;
};

HandAngles HandAnglesOf(const LeapHand& hand);

// The hand's orientation as a rotation (columns: direction, palm normal, their cross product,
// made orthonormal), device from hand.
Eigen::Matrix3d HandBasis(const LeapHand& hand);

// The rotation vector (axis × angle, radians, device axes) that turns orientation `from` into
// `to`: summed over a recording, how far the wrist turned about x (pitch), y (yaw), z (roll) —
// free of the angles' wrap-arounds and of yaw's singularity when the hand points up.
Eigen::Vector3d RotationBetween(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to);

}  // namespace lfd
