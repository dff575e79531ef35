#include "lfd/display/depth_retarget.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lfd/util/check.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

// Points this close to C's plane (mm) are not mapped: the perspective factor blows up there.
constexpr double kNearObserverMm = 1.0;
// Knots beyond this (mm, 100 km) are refused: no display or scene is that deep.
constexpr double kMaxKnotMm = 1e8;

}  // namespace

DepthRetarget::DepthRetarget(PiecewiseLinearMap display_z_from_placed_z, const Eigen::Vector3d& centre)
    : map_(std::move(display_z_from_placed_z)), centre_(centre) {
  LFD_REQUIRE(centre_.allFinite() && centre_.z() > 0.0,
              "depth retargeting: the central observer ({}, {}, {}) must be in front of the screen (z > 0)",
              centre_.x(), centre_.y(), centre_.z());
  for (size_t i = 0; i < map_.xs().size(); ++i) {
    LFD_REQUIRE(std::abs(map_.xs()[i]) <= kMaxKnotMm && std::abs(map_.ys()[i]) <= kMaxKnotMm,
                "depth retargeting: knot {} ({}, {}) is beyond ±{} mm", i, map_.xs()[i], map_.ys()[i], kMaxKnotMm);
  }
  LFD_REQUIRE(map_.xs().back() < centre_.z() && map_.ys().back() < centre_.z(),
              "depth retargeting: the nearest knot (placed z {} → display z {}) must lie in front of the "
              "central observer's plane z = {}",
              map_.xs().back(), map_.ys().back(), centre_.z());
}

bool DepthRetarget::IsIdentity() const {
  for (size_t i = 0; i < map_.xs().size(); ++i) {
    if (map_.xs()[i] != map_.ys()[i]) return false;
  }
  return true;
}

Eigen::Vector3d DepthRetarget::DisplayFromPlaced(const Eigen::Vector3d& p) const {
  const double z = DisplayZ(p.z());
  Eigen::Vector3d q = centre_ + (p - centre_) * ((centre_.z() - z) / (centre_.z() - p.z()));
  q.z() = z;  // exact, whatever the rounding of the factor
  return q;
}

Eigen::Vector3d DepthRetarget::PlacedFromDisplay(const Eigen::Vector3d& q) const {
  const double z = PlacedZ(q.z());
  Eigen::Vector3d p = centre_ + (q - centre_) * ((centre_.z() - z) / (centre_.z() - q.z()));
  p.z() = z;
  return p;
}

DepthRetarget::Preimage::Preimage(const DepthRetarget& r, const Ray& ray, double tolerance_mm)
    : r_(&r), ray_(ray), tolerance_(tolerance_mm) {
  LFD_CHECK(ray.direction.z() < 0.0, "a display ray must run towards the screen (direction z < 0), got {}",
            ray.direction.z());
  LFD_CHECK(tolerance_mm > 0.0, "tolerance {} mm", tolerance_mm);
  const double cz = r.centre_.z();
  const std::vector<double>& xs = r.map_.xs();
  // Display z where tracing starts and where the straight tail begins (placed z a knot span
  // beyond the farthest knot).
  z_ = std::min({ray.origin.z(), r.DisplayZ(0.5 * (xs.back() + cz)), cz - kNearObserverMm});
  z_tail_ = r.DisplayZ(xs.front() - (xs.back() - xs.front()));
  // |A|: the display ray's distance from C in C's plane; the curvature scales with it.
  offset_ = (ray.At(RayParameterAtZ(ray, cz)) - r.centre_).norm();
  from_ = PlacedAt(z_);
}

Eigen::Vector3d DepthRetarget::Preimage::PlacedAt(double z) const {
  return r_->PlacedFromDisplay(ray_.At(RayParameterAtZ(ray_, z)));
}

bool DepthRetarget::Preimage::Next(Segment* segment) {
  while (!done_) {
    // A bound on the work per ray whatever the function (a broken one must not hang a render):
    // after it, or once the arithmetic has left the finite numbers, the straight tail.
    if (++pieces_ > kMaxPieces || !std::isfinite(z_) || !from_.allFinite()) {
      done_ = true;
      if (!from_.allFinite()) return false;
      segment->ray.origin = from_;
      segment->ray.direction = ray_.direction;
      segment->t_max = std::numeric_limits<double>::infinity();
      return true;
    }
    const double cz = r_->centre_.z();
    const std::vector<double>& xs = r_->map_.xs();
    const std::vector<double>& ys = r_->map_.ys();
    // The segment of f holding display depths just below z: its f⁻¹ slope α and offset γ.
    const size_t k = static_cast<size_t>(std::lower_bound(ys.begin(), ys.end(), z_) - ys.begin());
    const size_t i = std::clamp<size_t>(k, 1, ys.size() - 1) - 1;  // knots i, i + 1
    const double alpha = (xs[i + 1] - xs[i]) / (ys[i + 1] - ys[i]);
    const double gamma = (cz - r_->PlacedZ(z_)) - alpha * (cz - z_);
    const double u = cz - z_;
    const double bend = std::abs(gamma) * offset_;  // |p''| = 2·bend/u³
    Eigen::Vector3d to;
    double t_max;
    // Straight from here on, along the asymptote's direction (the display ray's: p → −α·u·d/d_z):
    // within the tolerance of the curve once γ·|A|/u is, or past the tail depth.
    if (z_ <= z_tail_ || bend <= tolerance_ * u) {
      to = from_ + ray_.direction;
      t_max = std::numeric_limits<double>::infinity();
      done_ = true;
    } else {
      // Chord error ≤ h²·bend/(4·u³) for a step h in u (the curvature is largest at the near end).
      double next = z_ - std::sqrt(4.0 * tolerance_ * u * u * u / bend);
      if (k >= 1 && next < ys[k - 1]) next = ys[k - 1];  // bend exactly at the knot below
      if (next < z_tail_) next = z_tail_;
      to = PlacedAt(next);
      t_max = (to - from_).norm();
      z_ = next;
    }
    const double length = (to - from_).norm();
    if (!(length > 0.0)) continue;
    segment->ray.origin = from_;
    segment->ray.direction = (to - from_) / length;
    segment->t_max = t_max;
    from_ = to;
    return true;
  }
  return false;
}

void DepthRetarget::PlacedSegments(const Ray& ray, double tolerance_mm, std::vector<Segment>* segments) const {
  segments->clear();
  Preimage walk(*this, ray, tolerance_mm);
  Segment s;
  while (walk.Next(&s)) segments->push_back(s);
}

nlohmann::json DepthRetarget::ToJson() const {
  return {{"placed_z", map_.xs()}, {"display_z", map_.ys()}, {"centre", {centre_.x(), centre_.y(), centre_.z()}}};
}

DepthRetarget DepthRetarget::FromJson(const JsonValue& json) {
  json.ExpectOnlyKeys({"placed_z", "display_z", "centre"});
  auto list = [&](const char* key) {
    const JsonValue v = json.Get(key);
    std::vector<double> out;
    for (const JsonValue& e : v.Elements()) out.push_back(e.AsDouble());
    if (out.size() < 2) v.Fail("an array of at least 2 depths (mm)");
    for (size_t i = 1; i < out.size(); ++i) {
      if (!(out[i] > out[i - 1])) v.At(i).Fail(fmt::format("a depth above the previous one ({})", out[i - 1]));
    }
    return out;
  };
  std::vector<double> xs = list("placed_z"), ys = list("display_z");
  for (const char* key : {"placed_z", "display_z"}) {
    const std::vector<double>& v = key[0] == 'p' ? xs : ys;
    for (size_t i = 0; i < v.size(); ++i) {
      if (std::abs(v[i]) > kMaxKnotMm) json.Get(key).At(i).Fail(fmt::format("a depth within ±{:g} mm", kMaxKnotMm));
    }
  }
  if (xs.size() != ys.size()) {
    json.Get("display_z").Fail(fmt::format("as many depths as placed_z ({})", xs.size()));
  }
  const auto c = json.Get("centre").AsDoubleArray<3>();
  const Eigen::Vector3d centre(c[0], c[1], c[2]);
  if (!(centre.cwiseAbs().maxCoeff() <= kMaxKnotMm)) json.Get("centre").Fail(fmt::format("a point within ±{:g} mm", kMaxKnotMm));
  if (!(centre.z() > xs.back() && centre.z() > ys.back())) {
    json.Get("centre").Fail("a central observer in front of every knot (z above the largest placed_z and display_z)");
  }
  return DepthRetarget(PiecewiseLinearMap(std::move(xs), std::move(ys)), centre);
}

}  // namespace lfd
