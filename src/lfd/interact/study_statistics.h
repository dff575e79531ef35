#pragma once
// The statistics of the direct-touch study (thesis 5.4.2): Student's two-sample t-test with its
// two-sided p (the thesis reports t(22) for 12 participants per condition), and the summary a
// box plot draws.

#include <vector>

namespace lfd {

struct TTest {
  double t = 0.0;   // (mean a − mean b) / pooled standard error
  double df = 0.0;  // n_a + n_b − 2
  double p = 1.0;   // two-sided
};

// InputError when either sample has fewer than two values or both have no spread.
TTest StudentTTest(const std::vector<double>& a, const std::vector<double>& b);

// P(|T| ≥ |t|) for Student's t with df degrees of freedom.
double StudentTwoSidedP(double t, double df);

// The regularised incomplete beta function I_x(a, b), x in [0, 1], a, b > 0 (continued
// fraction, Lentz's method; relative error below 1e-12).
double RegularizedIncompleteBeta(double x, double a, double b);

struct BoxSummary {
  double min = 0, q1 = 0, median = 0, q3 = 0, max = 0;  // quartiles by linear interpolation
  double low_whisker = 0, high_whisker = 0;             // the furthest values within 1.5 IQR of the box
  std::vector<double> outliers;                         // beyond the whiskers
  double mean = 0, sd = 0;                              // sd with n − 1
};
BoxSummary Summarize(std::vector<double> values);  // InputError when empty

}  // namespace lfd
