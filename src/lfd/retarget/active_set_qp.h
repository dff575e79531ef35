#pragma once
// A general dense convex QP solver, the primal active-set method (Nocedal & Wright,
// "Numerical Optimization", Algorithm 16.3): the independent reference the exact spring
// solver is tested and benchmarked against (spring_solver_test.cc, bench/retarget_bench.cc).
// It knows nothing of the spring problem's structure: G, the constraints and a feasible start
// are all it is given, and every iteration solves the full KKT system.
//
//   minimise ½·xᵀGx + cᵀx  subject to  A_eq·x = b_eq,  A_in·x ≥ b_in.

#include <vector>

#include <Eigen/Dense>

namespace lfd {

struct ActiveSetQpResult {
  Eigen::VectorXd x;
  int iterations = 0;
  bool converged = false;
};

// G must be positive definite on the null space of the active constraints; x0 must be
// feasible.
inline ActiveSetQpResult SolveQpActiveSet(const Eigen::MatrixXd& G, const Eigen::VectorXd& c,
                                          const Eigen::MatrixXd& A_eq, const Eigen::VectorXd& b_eq,
                                          const Eigen::MatrixXd& A_in, const Eigen::VectorXd& b_in,
                                          const Eigen::VectorXd& x0, int max_iterations = 1000) {
  const int n = static_cast<int>(x0.size()), me = static_cast<int>(A_eq.rows()),
            mi = static_cast<int>(A_in.rows());
  const double tol = 1e-12 * (1.0 + G.cwiseAbs().maxCoeff());
  ActiveSetQpResult r;
  r.x = x0;
  if (me && (A_eq * x0 - b_eq).lpNorm<Eigen::Infinity>() > 1e-9 * (1.0 + b_eq.lpNorm<Eigen::Infinity>())) {
    return r;  // not a feasible start
  }
  std::vector<bool> active(static_cast<size_t>(mi), false);
  for (int i = 0; i < mi; ++i) active[static_cast<size_t>(i)] = std::abs(A_in.row(i).dot(r.x) - b_in(i)) <= 1e-12;
  for (r.iterations = 0; r.iterations < max_iterations; ++r.iterations) {
    std::vector<int> w;
    for (int i = 0; i < mi; ++i) {
      if (active[static_cast<size_t>(i)]) w.push_back(i);
    }
    const int m = me + static_cast<int>(w.size());
    // KKT: [G Aᵀ; A 0]·[p; −μ] = [−g; 0].
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
    K.topLeftCorner(n, n) = G;
    Eigen::MatrixXd A(m, n);
    if (me) A.topRows(me) = A_eq;
    for (size_t k = 0; k < w.size(); ++k) A.row(me + static_cast<int>(k)) = A_in.row(w[k]);
    K.topRightCorner(n, m) = A.transpose();
    K.bottomLeftCorner(m, n) = A;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
    rhs.head(n) = -(G * r.x + c);
    const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
    const Eigen::VectorXd p = sol.head(n);
    if (p.lpNorm<Eigen::Infinity>() <= 1e-11 * (1.0 + r.x.lpNorm<Eigen::Infinity>())) {
      // Multipliers of the active inequalities: μ = −sol tail.
      int worst = -1;
      double worst_mu = -tol;
      for (size_t k = 0; k < w.size(); ++k) {
        const double mu = -sol(n + me + static_cast<int>(k));
        if (mu < worst_mu) {
          worst_mu = mu;
          worst = w[k];
        }
      }
      if (worst < 0) {
        r.converged = true;
        return r;
      }
      active[static_cast<size_t>(worst)] = false;
      continue;
    }
    double alpha = 1.0;
    int blocking = -1;
    for (int i = 0; i < mi; ++i) {
      if (active[static_cast<size_t>(i)]) continue;
      const double ap = A_in.row(i).dot(p);
      if (ap < 0.0) {
        const double step = (b_in(i) - A_in.row(i).dot(r.x)) / ap;
        if (step < alpha) {
          alpha = std::max(0.0, step);
          blocking = i;
        }
      }
    }
    r.x += alpha * p;
    if (blocking >= 0) active[static_cast<size_t>(blocking)] = true;
  }
  return r;
}

}  // namespace lfd
