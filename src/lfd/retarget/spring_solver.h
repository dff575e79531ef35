#pragma once
// The spring problem of content-adaptive depth retargeting (thesis 4.4.1, eq. 4.1, after Graf
// et al.): the scene's depth range is cut into n clusters, cluster i a spring of rest length
// X_i (its scene depth) and stiffness K_i (its saliency); squeeze the springs into the
// display's depth budget D_d:
//
//   minimise Σ ½·K_i·(S_i − X_i)²  subject to  Σ S_i = D_d,  S_i ≥ S_min.
//
// The thesis hands this to a general QP solver (its notation is QuadProg++'s Goldfarb–Idnani).
// The problem is separable, so it is solved exactly: the KKT conditions give
// S_i(λ) = max(S_min, X_i − λ/K_i), and Σ S_i(λ) is continuous, non-increasing and piecewise
// linear in λ, with breakpoints K_i·(X_i − S_min): sort them and find the piece where the sum
// is D_d, O(n log n).

#include <vector>

namespace lfd {

struct SpringProblem {
  std::vector<double> rest_lengths;  // X_i (> 0)
  std::vector<double> stiffness;     // K_i (≥ 0; 0: the spring has no say, S_i goes to S_min)
  double total = 0.0;                // D_d (> 0)
  double min_length = 0.0;           // S_min (≥ 0)

  // InputError naming the field: sizes differ or are zero, a value out of range, or the
  // problem is infeasible (n·S_min > D_d).
  void Check() const;
};

struct SpringSolution {
  std::vector<double> lengths;  // S_i
  double lambda = 0.0;          // the multiplier of Σ S_i = D_d
};

// The exact minimiser. Where it is not unique (clusters with zero stiffness while the others
// are not squeezed: λ = 0), those clusters share what is left equally.
SpringSolution SolveSprings(const SpringProblem& problem);

// Σ ½·K_i·(S_i − X_i)².
double SpringEnergy(const SpringProblem& problem, const std::vector<double>& lengths);

}  // namespace lfd
