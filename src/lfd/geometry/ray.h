#pragma once

#include <Eigen/Core>

namespace lfd {

// A ray origin + t·direction, t ≥ 0. The direction is unit length unless a function says
// otherwise.
struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();

  Eigen::Vector3d At(double t) const { return origin + t * direction; }
};

// The t at which the ray meets the plane z = z0, or a negative value when it runs parallel.
inline double RayParameterAtZ(const Ray& ray, double z0) {
  if (ray.direction.z() == 0.0) return -1.0;
  return (z0 - ray.origin.z()) / ray.direction.z();
}

}  // namespace lfd
