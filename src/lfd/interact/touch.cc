#include "lfd/interact/touch.h"

#include <cmath>

#include "lfd/util/error.h"

namespace lfd {

void TouchOptions::Check() const {
  LFD_REQUIRE(std::isfinite(margin_mm) && margin_mm >= 0, "touch: margin_mm {} must be ≥ 0", margin_mm);
  LFD_REQUIRE(std::isfinite(dwell_s) && dwell_s > 0, "touch: dwell_s {} must be > 0", dwell_s);
  LFD_REQUIRE(std::isfinite(dropout_tolerance_s) && dropout_tolerance_s >= 0, "touch: dropout_tolerance_s {} must be ≥ 0",
              dropout_tolerance_s);
}

TouchDetector::TouchDetector(const Display& display, std::vector<Eigen::Vector3d> targets, const TouchOptions& o)
    : targets_(std::move(targets)), options_(o) {
  o.Check();
  LFD_REQUIRE(!targets_.empty(), "touch: no targets; expected at least one");
  for (size_t k = 0; k < targets_.size(); ++k) {
    LFD_REQUIRE(targets_[k].allFinite(), "touch: target {} centre is not finite; expected a point in display mm", k);
    radius_.push_back(display.SpatialResolutionMm(targets_[k].z()) / 2 + o.margin_mm);
  }
}

std::optional<int> TouchDetector::Update(double t, const std::optional<Eigen::Vector3d>& tip) {
  LFD_REQUIRE(std::isfinite(t) && t >= last_t_, "touch: frame time {} s before the previous one ({} s)", t, last_t_);
  last_t_ = t;
  std::optional<int> inside;
  if (tip && tip->allFinite()) {
    double best = 1e300;
    for (size_t k = 0; k < targets_.size(); ++k) {
      const double d = (*tip - targets_[k]).norm();
      if (d <= radius_[k] && d < best) {
        best = d;
        inside = static_cast<int>(k);
      }
    }
    last_seen_ = t;
  } else if (current_ && t - last_seen_ <= options_.dropout_tolerance_s) {
    inside = current_;  // a short dropout keeps the dwell
  }
  if (inside != current_) {
    current_ = inside;
    entered_ = t;
    reported_ = false;
  }
  if (current_ && !reported_ && t - entered_ >= options_.dwell_s) {
    reported_ = true;
    return current_;
  }
  return std::nullopt;
}

}  // namespace lfd
