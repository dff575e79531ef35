#include "lfd/display/cubic_warp.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace lfd {
namespace {

// Monomials and their partial derivatives at normalised (x, y).
struct Monomials {
  std::array<double, 10> m, dx, dy;
};

Monomials Evaluate(double x, double y) {
  Monomials r;
  r.m = {1, x, y, x * x, x * y, y * y, x * x * x, x * x * y, x * y * y, y * y * y};
  r.dx = {0, 1, 0, 2 * x, y, 0, 3 * x * x, 2 * x * y, y * y, 0};
  r.dy = {0, 0, 1, 0, x, 2 * y, 0, x * x, 2 * x * y, 3 * y * y};
  return r;
}

double Dot(const std::array<double, 10>& a, const std::array<double, 10>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

bool CubicWarp::IsIdentity() const {
  return std::all_of(du.begin(), du.end(), [](double c) { return c == 0.0; }) &&
         std::all_of(dv.begin(), dv.end(), [](double c) { return c == 0.0; });
}

Eigen::Vector2d CubicWarp::Apply(const Eigen::Vector2d& ideal, int width, int height) const {
  const double hw = 0.5 * width, hh = 0.5 * height;
  const Monomials m = Evaluate((ideal.x() - hw) / hw, (ideal.y() - hh) / hh);
  return ideal + Eigen::Vector2d(Dot(du, m.m), Dot(dv, m.m));
}

Eigen::Matrix2d CubicWarp::Jacobian(const Eigen::Vector2d& ideal, int width, int height) const {
  const double hw = 0.5 * width, hh = 0.5 * height;
  const Monomials m = Evaluate((ideal.x() - hw) / hw, (ideal.y() - hh) / hh);
  Eigen::Matrix2d j;
  j << 1.0 + Dot(du, m.dx) / hw, Dot(du, m.dy) / hh,  //
      Dot(dv, m.dx) / hw, 1.0 + Dot(dv, m.dy) / hh;
  return j;
}

Eigen::Vector2d CubicWarp::Invert(const Eigen::Vector2d& actual, int width, int height) const {
  if (IsIdentity()) return actual;
  Eigen::Vector2d ideal = actual;
  for (int iteration = 0; iteration < 20; ++iteration) {
    const Eigen::Vector2d residual = Apply(ideal, width, height) - actual;
    if (residual.squaredNorm() < 1e-24) break;
    ideal -= Jacobian(ideal, width, height).inverse() * residual;
  }
  return ideal;
}

double CubicWarp::MinJacobianDeterminant(int width, int height) const {
  double min_det = 1.0;
  constexpr int kSteps = 16;
  for (int i = 0; i <= kSteps; ++i) {
    for (int j = 0; j <= kSteps; ++j) {
      const Eigen::Vector2d p(width * static_cast<double>(i) / kSteps,
                              height * static_cast<double>(j) / kSteps);
      min_det = std::min(min_det, Jacobian(p, width, height).determinant());
    }
  }
  return min_det;
}

}  // namespace lfd
