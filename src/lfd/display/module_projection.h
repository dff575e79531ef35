#pragma once
// How one projection module maps framebuffer pixels to light rays (thesis 2.2): an ideal
// pinhole given as a 3×4 matrix from display space (mm) to pixel coordinates, followed by the
// cubic 2D warp of calibration. Pixel (u, v) has its centre at (u + 0.5, v + 0.5); functions
// take continuous framebuffer positions.
//
// For generated and pinhole-listed modules the module frame has x right (as a viewer in front
// of the screen sees it), y up and z towards the screen, and image rows grow downwards: the
// module image is stored as it appears on the screen from the front.

#include <optional>

#include <Eigen/Core>

#include "lfd/display/cubic_warp.h"

namespace lfd {

class ModuleProjection {
 public:
  // From a calibrated projection matrix (pixel_from_display, homogeneous). Throws InputError
  // (with `what` naming the module) when it is degenerate.
  static ModuleProjection FromMatrix(const Eigen::Matrix<double, 3, 4>& pixel_from_display,
                                     int width, int height, const CubicWarp& warp,
                                     const std::string& what);
  // An ideal pinhole at `centre` whose axes are the rows of module_from_display, with full
  // horizontal and vertical fields of view (degrees) and principal point (pixels).
  static ModuleProjection Pinhole(const Eigen::Vector3d& centre,
                                  const Eigen::Matrix3d& module_from_display, double fov_x_deg,
                                  double fov_y_deg, const Eigen::Vector2d& principal_point,
                                  int width, int height, const CubicWarp& warp,
                                  const std::string& what);

  int width() const { return width_; }
  int height() const { return height_; }
  const Eigen::Vector3d& centre() const { return centre_; }
  const Eigen::Matrix<double, 3, 4>& pixel_from_display() const { return pixel_from_display_; }
  const CubicWarp& warp() const { return warp_; }

  // Framebuffer position of the light that passes through p_in_display; nullopt when the
  // point lies behind the module.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_in_display) const;
  // Unit direction (display frame) of the light leaving the module at framebuffer position
  // `pixel`.
  Eigen::Vector3d DirectionOfPixel(const Eigen::Vector2d& pixel) const;
  // Direction (not normalised) through an ideal (unwarped) pixel position: the hot-loop form
  // of DirectionOfPixel.
  Eigen::Vector3d DirectionOfIdealPixel(double x, double y) const {
    return direction_from_pixel_.col(0) * x + direction_from_pixel_.col(1) * y + direction_from_pixel_.col(2);
  }
  bool has_warp() const { return has_warp_; }
  bool InViewport(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= 0.0 && pixel.y() >= 0.0 && pixel.x() <= width_ && pixel.y() <= height_;
  }

 private:
  int width_ = 0, height_ = 0;
  Eigen::Matrix<double, 3, 4> pixel_from_display_;
  CubicWarp warp_;
  bool has_warp_ = false;
  Eigen::Vector3d centre_;
  Eigen::Matrix3d direction_from_pixel_;  // inverse of the left 3×3 block
};

}  // namespace lfd
