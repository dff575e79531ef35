#pragma once
// A hand's orientation (thesis 5.3's wrist rotation) from its direction and palm normal
// (Leap_JSON.rst), and the rotation between two orientations.

#include <Eigen/Core>

#include "lfd/interact/leap_frame.h"

namespace lfd {

// The hand's orientation as a rotation (columns: direction, palm normal, their cross product,
// made orthonormal), device from hand.
Eigen::Matrix3d HandBasis(const Eigen::Vector3d& direction, const Eigen::Vector3d& palm_normal);
inline Eigen::Matrix3d HandBasis(const LeapHand& hand) { return HandBasis(hand.direction, hand.palm_normal); }

// The rotation vector (axis × angle, radians, device axes) that turns orientation `from` into
// `to`: summed over a recording, how far the wrist turned about x (pitch), y (yaw), z (roll) —
// free of the angles' wrap-arounds and of yaw's singularity when the hand points up.
Eigen::Vector3d RotationBetween(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to);

}  // namespace lfd
