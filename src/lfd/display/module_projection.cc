#include "lfd/display/module_projection.h"

#include <cmath>

#include <Eigen/Geometry>

#include "lfd/util/error.h"

namespace lfd {

ModuleProjection ModuleProjection::FromMatrix(const Eigen::Matrix<double, 3, 4>& pixel_from_display,
                                              int width, int height, const CubicWarp& warp,
                                              const std::string& what) {
  LFD_REQUIRE(width > 0 && height > 0, "{}: resolution must be positive, got {}×{}", what, width,
              height);
  LFD_REQUIRE(pixel_from_display.allFinite(), "{}: projection holds a non-finite number", what);
  const Eigen::Matrix3d left = pixel_from_display.leftCols<3>();
  const double det = left.determinant();
  LFD_REQUIRE(std::abs(det) > 1e-12 * std::pow(left.norm(), 3),
              "{}: projection matrix is degenerate (its left 3×3 block is singular)", what);
  ModuleProjection m;
  m.width_ = width;
  m.height_ = height;
  m.warp_ = warp;
  m.has_warp_ = !warp.IsIdentity();
  m.pixel_from_display_ = pixel_from_display;
  m.centre_ = -left.inverse() * pixel_from_display.col(3);
  // Make the homogeneous w positive for points in front of the module (towards the screen,
  // +z), so that Project() can tell front from back whatever the matrix's overall sign.
  const Eigen::Vector3d ahead = m.centre_ + Eigen::Vector3d(0, 0, 1);
  if ((pixel_from_display * ahead.homogeneous()).z() < 0.0) m.pixel_from_display_ *= -1.0;
  m.direction_from_pixel_ = m.pixel_from_display_.leftCols<3>().inverse();
  const double min_det = warp.MinJacobianDeterminant(width, height);
  LFD_REQUIRE(min_det > 0.2,
              "{}: warp folds over or stretches too much (smallest Jacobian determinant {:.3f} "
              "over the viewport, expected > 0.2)",
              what, min_det);
  return m;
}

ModuleProjection ModuleProjection::Pinhole(const Eigen::Vector3d& centre,
                                           const Eigen::Matrix3d& module_from_display,
                                           double fov_x_deg, double fov_y_deg,
                                           const Eigen::Vector2d& principal_point, int width,
                                           int height, const CubicWarp& warp,
                                           const std::string& what) {
  LFD_REQUIRE(fov_x_deg > 0.0 && fov_x_deg < 180.0 && fov_y_deg > 0.0 && fov_y_deg < 180.0,
              "{}: field of view must be in (0, 180) degrees, got {}×{}", what, fov_x_deg,
              fov_y_deg);
  LFD_REQUIRE(module_from_display.row(2).z() > 0.0,
              "{}: module faces away from the screen (its optical axis must point towards +z)",
              what);
  const double fx = 0.5 * width / std::tan(0.5 * fov_x_deg * M_PI / 180.0);
  const double fy = 0.5 * height / std::tan(0.5 * fov_y_deg * M_PI / 180.0);
  Eigen::Matrix3d k;
  // Rows grow downwards while module y points up.
  k << fx, 0, principal_point.x(), 0, -fy, principal_point.y(), 0, 0, 1;
  Eigen::Matrix<double, 3, 4> rt;
  rt.leftCols<3>() = module_from_display;
  rt.col(3) = -module_from_display * centre;
  return FromMatrix(k * rt, width, height, warp, what);
}

std::optional<Eigen::Vector2d> ModuleProjection::Project(const Eigen::Vector3d& p_in_display) const {
  const Eigen::Vector3d h = pixel_from_display_ * p_in_display.homogeneous();
  if (!(h.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d ideal = h.head<2>() / h.z();
  return has_warp_ ? warp_.Apply(ideal, width_, height_) : ideal;
}

Eigen::Vector3d ModuleProjection::DirectionOfPixel(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d ideal = has_warp_ ? warp_.Invert(pixel, width_, height_) : pixel;
  return DirectionOfIdealPixel(ideal.x(), ideal.y()).normalized();
}

}  // namespace lfd
