#pragma once
// Textured primitives for the procedural scenes (object space = world space; texture
// coordinates repeat `uv_scale` times across a face).

#include <Eigen/Core>

#include "lfd/scene/scene.h"

namespace lfd {

// A rectangle centred at `centre` spanning ±half_u and ±half_v; its front faces +normal
// (half_u × half_v). uv (0, 0) at centre − half_u + half_v (top-left seen from the front).
Mesh MakeQuad(const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& half_u,
              const Eigen::Vector3d& half_v, double uv_scale_u = 1.0, double uv_scale_v = 1.0);
// An axis-aligned box.
Mesh MakeBox(const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& size,
             double uv_scale = 1.0);
// A UV sphere with `segments` around and `rings` from pole to pole.
Mesh MakeSphere(const std::string& name, const Eigen::Vector3d& centre, double radius,
                int segments = 48, int rings = 24, double uv_scale = 1.0);
// A closed vertical cylinder standing on `base_centre`.
Mesh MakeCylinder(const std::string& name, const Eigen::Vector3d& base_centre, double radius,
                  double height, int segments = 48, double uv_scale = 1.0);

}  // namespace lfd
