#pragma once
// The Embree ray tracer: exact, deterministic ground truth for cameras, display modules and
// eyes. The scene is baked into one frame (the world for camera captures, the display for
// module and eye renders) at one animation frame, so rays need no transform and the depth of
// a hit is read directly in that frame.
//
// Determinism: Embree builds the BVH in a one-thread arena (a fixed structure whatever
// --threads says), every ray is traced and shaded on its own, and hit distances are refined in double
// precision against the hit triangle's plane, so renders are bit-identical across runs and
// thread counts.

#include <cstdint>
#include <limits>
#include <memory>

#include <Eigen/Core>

#include "lfd/geometry/ray.h"
#include "lfd/geometry/rigid3.h"
#include "lfd/scene/scene.h"

namespace lfd {

struct Hit {
  Eigen::Vector3f colour = Eigen::Vector3f::Zero();  // shaded, in [0, 1]; background on a miss
  double distance = std::numeric_limits<double>::infinity();  // along the unit ray direction
  Eigen::Vector3d point = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  int object_id = -1;  // −1 on a miss
  bool hit() const { return object_id >= 0; }
};

class RayTracer {
 public:
  // Bakes `scene` at animation `frame` into the frame given by frame_from_world (e.g. the
  // display: DisplayFromWorld). Throws InputError on an invalid scene.
  RayTracer(const Scene& scene, const Sim3d& frame_from_world, int frame = 0);
  ~RayTracer();
  RayTracer(const RayTracer&) = delete;
  RayTracer& operator=(const RayTracer&) = delete;

  // The rays Trace accepts, in the tracer's frame and its unit, as the floats Embree is given:
  // every origin coordinate within ±kMaxOriginCoordinate, a unit direction (squared length
  // within kUnitTolerance of 1), and t_max ≥ 0 (+inf allowed); NaN and infinities fail each.
  // Each packet is checked before it reaches Embree, whose own check (|coordinate| ≤ 1.8e18,
  // no NaN) is an assertion that aborts the process; a ray that fails throws InputError naming
  // it. 1e9: a float's step there is 64 units, so a ray from farther means nothing in any
  // frame lfd bakes (display mm, world metres, a rig's unit); eyes are bounded far tighter
  // (kMaxEyeCoordinateMm, display_geometry.h).
  static constexpr double kMaxOriginCoordinate = 1e9;
  static constexpr double kUnitTolerance = 1e-3;

  // Traces n rays (unit directions, in the tracer's frame) in packets of 8. Thread-safe.
  // Throws InputError, before tracing that packet, for a ray outside the bounds above.
  void Trace(const Ray* rays, int n, Hit* hits) const;
  // The same for segments: ray i ends at t_max[i] (a miss beyond it).
  void Trace(const Ray* rays, const double* t_max, int n, Hit* hits) const;
  Hit Trace(const Ray& ray) const;

  const Sim3d& frame_from_world() const { return frame_from_world_; }
  size_t triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Sim3d frame_from_world_;
};

}  // namespace lfd
