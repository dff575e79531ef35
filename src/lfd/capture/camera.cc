#include "lfd/capture/camera.h"

#include <cmath>

#include <Eigen/LU>

#include "lfd/util/error.h"
#include "lfd/util/path_names.h"

namespace lfd {

bool Camera::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

Eigen::Vector3d Camera::Centre() const { return camera_from_world.Inverse().translation; }

double Camera::HorizontalFovDeg() const {
  return 2.0 * std::atan(0.5 * width / K(0, 0)) * 180.0 / M_PI;
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& p) const {
  const auto& [k1, k2, p1, p2, k3, k4, k5, k6] = distortion;
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1.0 + k1 * r2 + k2 * r4 + k3 * r6) / (1.0 + k4 * r2 + k5 * r4 + k6 * r6);
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& distorted) const {
  if (!HasDistortion()) return distorted;
  Eigen::Vector2d p = distorted;
  constexpr double kStep = 1e-7;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const Eigen::Vector2d residual = Distort(p) - distorted;
    if (residual.squaredNorm() < 1e-28) break;
    Eigen::Matrix2d j;
    j.col(0) = (Distort(p + Eigen::Vector2d(kStep, 0)) - Distort(p - Eigen::Vector2d(kStep, 0))) / (2 * kStep);
    j.col(1) = (Distort(p + Eigen::Vector2d(0, kStep)) - Distort(p - Eigen::Vector2d(0, kStep))) / (2 * kStep);
    p -= j.inverse() * residual;
  }
  return p;
}

std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& p_in_world) const {
  const Eigen::Vector3d p = camera_from_world * p_in_world;
  if (!(p.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d d = Distort(p.head<2>() / p.z());
  return Eigen::Vector2d(K(0, 0) * d.x() + K(0, 1) * d.y() + K(0, 2), K(1, 1) * d.y() + K(1, 2));
}

namespace {

// The undistorted normalised coordinates (x/z, y/z) of a pixel position.
Eigen::Vector2d NormalisedOfPixel(const Camera& c, const Eigen::Vector2d& pixel) {
  const double y = (pixel.y() - c.K(1, 2)) / c.K(1, 1);
  const double x = (pixel.x() - c.K(0, 2) - c.K(0, 1) * y) / c.K(0, 0);
  return c.Undistort(Eigen::Vector2d(x, y));
}

}  // namespace

Eigen::Vector3d Camera::Unproject(const Eigen::Vector2d& pixel, double depth) const {
  const Eigen::Vector2d n = NormalisedOfPixel(*this, pixel);
  return camera_from_world.Inverse() * Eigen::Vector3d(n.x() * depth, n.y() * depth, depth);
}

Ray Camera::RayOfPixel(const Eigen::Vector2d& pixel) const {
  // One pose inversion per ray (this runs for every pixel of a camera render).
  const Rigid3d world_from_camera = camera_from_world.Inverse();
  const Eigen::Vector2d n = NormalisedOfPixel(*this, pixel);
  Ray ray;
  ray.origin = world_from_camera.translation;
  ray.direction = (world_from_camera.rotation * Eigen::Vector3d(n.x(), n.y(), 1.0)).normalized();
  return ray;
}

void Camera::Check(const std::string& what) const {
  // The name becomes a file name in capture folders and masks.
  RequireSafePathName(name, what + ": name");
  LFD_REQUIRE(width > 0 && height > 0, "{}: image size must be positive, got {}×{}", what, width,
              height);
  LFD_REQUIRE(K.allFinite() && K(0, 0) > 0.0 && K(1, 1) > 0.0 && K(2, 2) == 1.0 && K(1, 0) == 0.0 &&
                  K(2, 0) == 0.0 && K(2, 1) == 0.0,
              "{}: K must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0", what);
  for (double d : distortion) {
    LFD_REQUIRE(std::isfinite(d), "{}: distortion coefficients must be finite", what);
  }
  LFD_REQUIRE(camera_from_world.translation.allFinite() &&
                  camera_from_world.rotation.coeffs().allFinite(),
              "{}: pose must be finite", what);
}

Eigen::Matrix3d IntrinsicsFromFov(int width, int height, double fov_x_deg) {
  const double f = 0.5 * width / std::tan(0.5 * fov_x_deg * M_PI / 180.0);
  Eigen::Matrix3d k;
  k << f, 0, 0.5 * width, 0, f, 0.5 * height, 0, 0, 1;
  return k;
}

}  // namespace lfd
