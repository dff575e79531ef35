#pragma once
// A strictly increasing piecewise-linear map y = f(x) through knots (x_i, y_i), extended
// linearly beyond the end knots. Depth retargeting (thesis 4.4) maps scene depth to display
// depth with one of these; its inverse takes display-space candidates back to the scene
// (thesis Algorithm 1).

#include <vector>

namespace lfd {

class PiecewiseLinearMap {
 public:
  // Knots must be strictly increasing in both x and y, at least two (InputError otherwise).
  PiecewiseLinearMap(std::vector<double> xs, std::vector<double> ys);

  double operator()(double x) const { return Eval(xs_, ys_, x); }
  double Inverse(double y) const { return Eval(ys_, xs_, y); }
  // dy/dx on the segment containing x.
  double Slope(double x) const;

  const std::vector<double>& xs() const { return xs_; }
  const std::vector<double>& ys() const { return ys_; }

 private:
  static double Eval(const std::vector<double>& from, const std::vector<double>& to, double v);
  std::vector<double> xs_, ys_;
};

}  // namespace lfd
