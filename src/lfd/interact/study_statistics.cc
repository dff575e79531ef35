#include "lfd/interact/study_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lfd/util/error.h"

namespace lfd {
namespace {

// The continued fraction of I_x(a, b) (modified Lentz), valid for x < (a + 1) / (a + b + 2).
double BetaContinuedFraction(double x, double a, double b) {
  constexpr double kTiny = 1e-300, kEps = 1e-15;
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1, d = 1 - qab * x / qap;
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 10000; ++m) {
    const int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < kEps) break;
  }
  return h;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double SumSquares(const std::vector<double>& v, double mean) {
  double s = 0;
  for (const double x : v) s += (x - mean) * (x - mean);
  return s;
}

double Quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(i + 1, sorted.size() - 1);
  return sorted[i] + (pos - static_cast<double>(i)) * (sorted[j] - sorted[i]);
}

}  // namespace

double RegularizedIncompleteBeta(double x, double a, double b) {
  LFD_REQUIRE(x >= 0 && x <= 1 && a > 0 && b > 0, "incomplete beta: expected x in [0, 1] and a, b > 0 (got {}, {}, {})", x, a, b);
  if (x == 0 || x == 1) return x;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * BetaContinuedFraction(x, a, b) / a;
  return 1 - front * BetaContinuedFraction(1 - x, b, a) / b;
}

double StudentTwoSidedP(double t, double df) {
  LFD_REQUIRE(df > 0 && !std::isnan(t), "t distribution: expected df > 0 and a t value (got {}, {})", df, t);
  if (std::isinf(t)) return 0.0;
  return RegularizedIncompleteBeta(df / (df + t * t), df / 2, 0.5);
}

TTest StudentTTest(const std::vector<double>& a, const std::vector<double>& b) {
  LFD_REQUIRE(a.size() >= 2 && b.size() >= 2, "t-test: expected at least two values a sample (got {} and {})", a.size(), b.size());
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  const double ma = Mean(a), mb = Mean(b);
  const double pooled = (SumSquares(a, ma) + SumSquares(b, mb)) / (na + nb - 2);
  LFD_REQUIRE(pooled > 0, "t-test: both samples are constant; the test is undefined");
  TTest r;
  r.df = na + nb - 2;
  r.t = (ma - mb) / std::sqrt(pooled * (1 / na + 1 / nb));
  r.p = StudentTwoSidedP(r.t, r.df);
  return r;
}

BoxSummary Summarize(std::vector<double> v) {
  LFD_REQUIRE(!v.empty(), "summary: no values");
  std::sort(v.begin(), v.end());
  BoxSummary s;
  s.min = v.front();
  s.max = v.back();
  s.q1 = Quantile(v, 0.25);
  s.median = Quantile(v, 0.5);
  s.q3 = Quantile(v, 0.75);
  const double iqr = s.q3 - s.q1;
  s.low_whisker = s.q1;
  s.high_whisker = s.q3;
  for (const double x : v) {
    if (x < s.q1 - 1.5 * iqr || x > s.q3 + 1.5 * iqr) {
      s.outliers.push_back(x);
    } else {
      s.low_whisker = std::min(s.low_whisker, x);
      s.high_whisker = std::max(s.high_whisker, x);
    }
  }
  s.mean = Mean(v);
  s.sd = v.size() > 1 ? std::sqrt(SumSquares(v, s.mean) / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

}  // namespace lfd
