#include "lfd/retarget/spring_solver.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "lfd/util/error.h"

namespace lfd {

void SpringProblem::Check() const {
  const size_t n = rest_lengths.size();
  LFD_REQUIRE(n >= 1, "spring problem: no clusters");
  LFD_REQUIRE(stiffness.size() == n, "spring problem: {} rest lengths but {} stiffnesses", n, stiffness.size());
  for (size_t i = 0; i < n; ++i) {
    LFD_REQUIRE(std::isfinite(rest_lengths[i]) && rest_lengths[i] > 0.0,
                "spring problem: rest_lengths[{}] = {}, expected a finite length > 0", i, rest_lengths[i]);
    LFD_REQUIRE(std::isfinite(stiffness[i]) && stiffness[i] >= 0.0,
                "spring problem: stiffness[{}] = {}, expected a finite value ≥ 0", i, stiffness[i]);
  }
  LFD_REQUIRE(std::isfinite(total) && total > 0.0, "spring problem: total = {}, expected a finite depth > 0", total);
  LFD_REQUIRE(std::isfinite(min_length) && min_length >= 0.0,
              "spring problem: min_length = {}, expected a finite length ≥ 0", min_length);
  LFD_REQUIRE(static_cast<double>(n) * min_length <= total * (1.0 + 1e-12),
              "spring problem: infeasible, {} clusters of at least min_length = {} need {} but total is {}", n,
              min_length, static_cast<double>(n) * min_length, total);
}

SpringSolution SolveSprings(const SpringProblem& p) {
  p.Check();
  const size_t n = p.rest_lengths.size();
  const double smin = p.min_length;
  SpringSolution out;
  out.lengths.assign(n, smin);
  // Springs with stiffness, by breakpoint b_i = K_i·(X_i − S_min): for λ < b_i spring i is free
  // (S_i = X_i − λ/K_i), for λ ≥ b_i it rests on S_min.
  std::vector<size_t> stiff;
  for (size_t i = 0; i < n; ++i) {
    if (p.stiffness[i] > 0.0) stiff.push_back(i);
  }
  const size_t zero = n - stiff.size();
  std::vector<double> breaks(n);
  for (size_t i : stiff) breaks[i] = p.stiffness[i] * (p.rest_lengths[i] - smin);
  std::sort(stiff.begin(), stiff.end(), [&](size_t a, size_t b) { return breaks[a] < breaks[b]; });
  // Walk the pieces from the right (every spring on S_min) to the left, keeping the sums over
  // the free springs (those with the largest breakpoints): Σ X_i and Σ 1/K_i.
  double sum_x = 0.0, sum_inv_k = 0.0;
  double lambda = 0.0;
  bool found = false;
  for (size_t j = stiff.size(); j-- > 0;) {
    const size_t i = stiff[j];
    sum_x += p.rest_lengths[i];
    sum_inv_k += 1.0 / p.stiffness[i];
    const size_t free = stiff.size() - j;
    // On the piece [b_{j−1}, b_j] the free springs are j … end: Σ S = sum_x − λ·sum_inv_k + (n − free)·S_min.
    const double l = (sum_x + static_cast<double>(n - free) * smin - p.total) / sum_inv_k;
    const double lo = j > 0 ? breaks[stiff[j - 1]] : -std::numeric_limits<double>::infinity();
    if (l >= lo) {
      lambda = std::min(l, breaks[i]);
      found = true;
      break;
    }
  }
  if (!found && stiff.empty()) lambda = 0.0;
  // Zero-stiffness springs rest on S_min while λ > 0; at λ ≤ 0 (the stiff springs are not
  // squeezed) they take up what is left, equally.
  if (zero > 0 && lambda <= 0.0) lambda = 0.0;
  double used = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (p.stiffness[i] > 0.0) out.lengths[i] = std::max(smin, p.rest_lengths[i] - lambda / p.stiffness[i]);
    if (p.stiffness[i] > 0.0) used += out.lengths[i];
  }
  if (zero > 0) {
    const double share = std::max(smin, (p.total - used) / static_cast<double>(zero));
    for (size_t i = 0; i < n; ++i) {
      if (p.stiffness[i] == 0.0) out.lengths[i] = share;
    }
  }
  out.lambda = lambda;
  return out;
}

double SpringEnergy(const SpringProblem& p, const std::vector<double>& s) {
  double e = 0.0;
  for (size_t i = 0; i < s.size(); ++i) e += 0.5 * p.stiffness[i] * (s[i] - p.rest_lengths[i]) * (s[i] - p.rest_lengths[i]);
  return e;
}

}  // namespace lfd
