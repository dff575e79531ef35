#pragma once
// The post-projection 2D warp of a calibrated module (thesis 2.2.2): after the module's
// projection matrix has been fitted, the remaining error is a cubic polynomial that maps the
// ideal (undistorted) pixel position to the actual (distorted) position in the framebuffer.

#include <array>

#include <Eigen/Core>

namespace lfd {

struct CubicWarp {
  // Offsets in pixels, each a full cubic in normalised coordinates x = (u − w/2)/(w/2),
  // y = (v − h/2)/(h/2) over the monomials 1, x, y, x², xy, y², x³, x²y, xy², y³:
  // actual = ideal + (Σ du_k·m_k, Σ dv_k·m_k).
  std::array<double, 10> du{};
  std::array<double, 10> dv{};

  bool IsIdentity() const;
  // Ideal pinhole position → framebuffer position, for a viewport of width × height.
  Eigen::Vector2d Apply(const Eigen::Vector2d& ideal, int width, int height) const;
  // Framebuffer position → ideal pinhole position (Newton's method; exact to ~1e-10 px for
  // warps that do not fold over, which Validate() guarantees).
  Eigen::Vector2d Invert(const Eigen::Vector2d& actual, int width, int height) const;
  // The Jacobian d(actual)/d(ideal).
  Eigen::Matrix2d Jacobian(const Eigen::Vector2d& ideal, int width, int height) const;
  // The smallest Jacobian determinant over a grid covering the viewport: it must stay well
  // above 0 for the warp to be invertible.
  double MinJacobianDeterminant(int width, int height) const;
};

}  // namespace lfd
