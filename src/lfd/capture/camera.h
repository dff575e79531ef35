#pragma once
// A capture camera (thesis 2.7.1, DESIGN.md "The capture model"): an OpenCV pinhole with
// optional distortion, x_cam = R·x_world + t (camera frame x right, y down, z forward).
//
// Pixel convention: lfd's, pixel (u, v) has its centre at (u + 0.5, v + 0.5), so K's principal
// point is 0.5 px larger than OpenCV's (whose pixel centres are integers). The importers
// convert; see docs/formats.md.

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "lfd/geometry/ray.h"
#include "lfd/geometry/rigid3.h"

namespace lfd {

struct Camera {
  std::string name;
  int width = 0, height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  // OpenCV's rational model: k1, k2, p1, p2, k3, k4, k5, k6 (zeros: no distortion).
  std::array<double, 8> distortion{};
  Rigid3d camera_from_world;

  bool HasDistortion() const;
  Eigen::Vector3d Centre() const;  // in world coordinates
  double HorizontalFovDeg() const;

  // Normalised image coordinates (x/z, y/z) → distorted normalised coordinates.
  Eigen::Vector2d Distort(const Eigen::Vector2d& undistorted) const;
  // Inverse of Distort (Newton's method).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted) const;

  // World point → pixel position; nullopt when the point is not in front of the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_in_world) const;
  // Pixel position + depth (camera z) → world point.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel, double depth) const;
  // The world ray through a pixel position, unit direction.
  Ray RayOfPixel(const Eigen::Vector2d& pixel) const;

  // InputError naming `what` on non-positive size, a singular K or non-finite numbers.
  void Check(const std::string& what) const;
};

// K for a camera of the given size and horizontal field of view, square pixels, principal
// point at the image centre.
Eigen::Matrix3d IntrinsicsFromFov(int width, int height, double fov_x_deg);

}  // namespace lfd
