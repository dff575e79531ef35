#pragma once
// Perspective depth retargeting (thesis 4.4, Figure 4.2; Algorithm 1). The scene is first
// placed at the scale that fills the screen (the *placed* frame: display axes and millimetres,
// depth not yet fitted); a strictly increasing piecewise-linear map f then takes placed depth z
// to display depth z' = f(z), and x, y move along the line to the central observer C, so the
// central view does not change:
//
//   p_in_display = C + (p_in_placed − C) · (C_z − f(z)) / (C_z − z).
//
// Within one segment of f, the preimage of a display ray is a plane curve p(u) = P + γ·A/u −
// α·u·d/d_z (u = C_z − z', A the ray's offset from C at C's plane, α the segment's slope of
// f⁻¹, γ its offset): straight only for rays through C. PlacedSegments follows it by finite
// differences (thesis Algorithm 1), with chords whose distance from the curve is bounded, so
// the ray tracer gives exact ground truth to that tolerance. It lives in display/ so that the
// ray tracer, converters and render nodes share it without the retargeting analysis above them.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "lfd/geometry/piecewise_linear.h"
#include "lfd/util/json.h"
#include "lfd/geometry/ray.h"

namespace lfd {

class DepthRetarget {
 public:
  // f through (placed_z[i], display_z[i]); C is the central observer (Display::observer()).
  // Every knot must lie in front of C's plane (z < C_z), InputError otherwise.
  DepthRetarget(PiecewiseLinearMap display_z_from_placed_z, const Eigen::Vector3d& centre);

  double DisplayZ(double placed_z) const { return map_(placed_z); }
  double PlacedZ(double display_z) const { return map_.Inverse(display_z); }
  Eigen::Vector3d DisplayFromPlaced(const Eigen::Vector3d& p_in_placed) const;
  Eigen::Vector3d PlacedFromDisplay(const Eigen::Vector3d& p_in_display) const;

  // One straight piece of a display ray's preimage: the placed-frame ray and how far along it
  // (unit direction; t_max = +inf for the last piece).
  struct Segment {
    Ray ray;
    double t_max = 0.0;
  };
  // The preimage of a display ray (running towards the screen) as chords within
  // `tolerance_mm` of the curve, in order along the ray, end to end, made one at a time (a
  // ray tracer stops at the first hit). It starts halfway between the nearest knot and the
  // observer's plane (nothing nearer is shown) and ends, after the farthest knot, with a
  // straight piece to infinity once the curve is within the tolerance of straight or a knot
  // span beyond the farthest knot.
  class Preimage {
   public:
    Preimage(const DepthRetarget& retarget, const Ray& display_ray, double tolerance_mm);
    // The next piece; false after the last.
    bool Next(Segment* segment);

   private:
    Eigen::Vector3d PlacedAt(double display_z) const;
    static constexpr int kMaxPieces = 4096;
    const DepthRetarget* r_;
    int pieces_ = 0;
    Ray ray_;
    double tolerance_, z_, z_tail_, offset_;
    Eigen::Vector3d from_;
    bool done_ = false;
  };
  // All pieces at once (`segments` cleared first).
  void PlacedSegments(const Ray& display_ray, double tolerance_mm, std::vector<Segment>* segments) const;

  const PiecewiseLinearMap& map() const { return map_; }
  const Eigen::Vector3d& centre() const { return centre_; }
  bool IsIdentity() const;

  // {"placed_z": [...], "display_z": [...], "centre": [x, y, z]} (mm).
  nlohmann::json ToJson() const;
  // InputError naming the source and field when malformed.
  static DepthRetarget FromJson(const JsonValue& json);

 private:
  PiecewiseLinearMap map_;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
};

}  // namespace lfd
