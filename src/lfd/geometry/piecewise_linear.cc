#include "lfd/geometry/piecewise_linear.h"

#include <algorithm>
#include <cmath>

#include "lfd/util/error.h"

namespace lfd {

PiecewiseLinearMap::PiecewiseLinearMap(std::vector<double> xs, std::vector<double> ys)
    : xs_(std::move(xs)), ys_(std::move(ys)) {
  LFD_REQUIRE(xs_.size() == ys_.size(), "piecewise-linear map: {} x knots but {} y knots",
              xs_.size(), ys_.size());
  LFD_REQUIRE(xs_.size() >= 2, "piecewise-linear map: expected at least 2 knots, got {}",
              xs_.size());
  for (size_t i = 0; i < xs_.size(); ++i) {
    LFD_REQUIRE(std::isfinite(xs_[i]) && std::isfinite(ys_[i]),
                "piecewise-linear map: knot {} is not finite", i);
    if (i > 0) {
      LFD_REQUIRE(xs_[i] > xs_[i - 1] && ys_[i] > ys_[i - 1],
                  "piecewise-linear map: knots must be strictly increasing, knot {} is not", i);
    }
  }
}

double PiecewiseLinearMap::Eval(const std::vector<double>& from, const std::vector<double>& to,
                                double v) {
  // Segment i spans [from[i], from[i+1]]; outside the knots the end segments extend.
  auto it = std::upper_bound(from.begin(), from.end(), v);
  size_t i = static_cast<size_t>(std::distance(from.begin(), it));
  i = std::clamp<size_t>(i, 1, from.size() - 1) - 1;
  const double t = (v - from[i]) / (from[i + 1] - from[i]);
  return to[i] + t * (to[i + 1] - to[i]);
}

double PiecewiseLinearMap::Slope(double x) const {
  auto it = std::upper_bound(xs_.begin(), xs_.end(), x);
  size_t i = static_cast<size_t>(std::distance(xs_.begin(), it));
  i = std::clamp<size_t>(i, 1, xs_.size() - 1) - 1;
  return (ys_[i + 1] - ys_[i]) / (xs_[i + 1] - xs_[i]);
}

}  // namespace lfd
