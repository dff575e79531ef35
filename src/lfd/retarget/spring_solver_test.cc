#include "lfd/retarget/spring_solver.h"

#include <gtest/gtest.h>

#include <numeric>
#include <random>

#include "lfd/retarget/active_set_qp.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

// The thesis' QP (eq. 4.2) handed to the general solver: G = diag(K), c = −K∘X,
// Σ S = D_d, S ≥ S_min, from the feasible start S = D_d / n.
Eigen::VectorXd SolveWithActiveSet(const SpringProblem& p, int* iterations = nullptr) {
  const int n = static_cast<int>(p.rest_lengths.size());
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd c(n);
  for (int i = 0; i < n; ++i) {
    G(i, i) = p.stiffness[static_cast<size_t>(i)];
    c(i) = -p.stiffness[static_cast<size_t>(i)] * p.rest_lengths[static_cast<size_t>(i)];
  }
  const Eigen::MatrixXd A_eq = Eigen::MatrixXd::Ones(1, n);
  const Eigen::VectorXd b_eq = Eigen::VectorXd::Constant(1, p.total);
  const ActiveSetQpResult r = SolveQpActiveSet(G, c, A_eq, b_eq, Eigen::MatrixXd::Identity(n, n),
                                               Eigen::VectorXd::Constant(n, p.min_length),
                                               Eigen::VectorXd::Constant(n, p.total / n));
  EXPECT_TRUE(r.converged);
  if (iterations) *iterations = r.iterations;
  return r.x;
}

void ExpectFeasible(const SpringProblem& p, const std::vector<double>& s) {
  ASSERT_EQ(s.size(), p.rest_lengths.size());
  double sum = 0.0;
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_GE(s[i], p.min_length - 1e-12) << "cluster " << i;
    sum += s[i];
  }
  EXPECT_NEAR(sum, p.total, 1e-9 * p.total);
}

SpringProblem RandomProblem(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> len(10, 200), k(0.01, 5), fraction(0.0, 0.9);
  SpringProblem p;
  for (int i = 0; i < n; ++i) {
    p.rest_lengths.push_back(len(rng));
    p.stiffness.push_back(k(rng) * k(rng));
  }
  const double sum = std::accumulate(p.rest_lengths.begin(), p.rest_lengths.end(), 0.0);
  std::uniform_real_distribution<double> squeeze(0.2, 1.3);  // some problems stretch instead
  p.total = sum * squeeze(rng);
  p.min_length = fraction(rng) * p.total / n;
  return p;
}

TEST(SpringSolver, MatchesTheGeneralActiveSetQpOnRandomProblems) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 64;
    const SpringProblem p = RandomProblem(rng, n);
    const SpringSolution exact = SolveSprings(p);
    ExpectFeasible(p, exact.lengths);
    const Eigen::VectorXd reference = SolveWithActiveSet(p);
    for (int i = 0; i < n; ++i) {
      ASSERT_NEAR(exact.lengths[static_cast<size_t>(i)], reference(i), 1e-9 * p.total)
          << "trial " << trial << " (n = " << n << ") cluster " << i << "; replay with seed 2024";
    }
    // The KKT conditions themselves: free springs share one λ = K_i·(X_i − S_i).
    for (int i = 0; i < n; ++i) {
      const double s = exact.lengths[static_cast<size_t>(i)];
      if (s > p.min_length + 1e-9) {
        EXPECT_NEAR(p.stiffness[static_cast<size_t>(i)] * (p.rest_lengths[static_cast<size_t>(i)] - s), exact.lambda,
                    1e-7 * (1 + std::abs(exact.lambda)));
      }
    }
    EXPECT_LE(SpringEnergy(p, exact.lengths),
              SpringEnergy(p, std::vector<double>(reference.data(), reference.data() + n)) * (1 + 1e-12) + 1e-12);
  }
}

TEST(SpringSolver, ZeroSaliencyClustersGoToTheMinimumWhenSqueezed) {
  SpringProblem p;
  p.rest_lengths = {100, 100, 100, 100};
  p.stiffness = {0, 1, 0, 3};
  p.total = 200;
  p.min_length = 10;
  const SpringSolution s = SolveSprings(p);
  ExpectFeasible(p, s.lengths);
  EXPECT_DOUBLE_EQ(s.lengths[0], 10);
  EXPECT_DOUBLE_EQ(s.lengths[2], 10);
  // The rest, 180, split so that K·(X − S) is equal: 1·(100 − a) = 3·(100 − b), a + b = 180.
  // a = 100 − 3·(100 − b) → a = 3b − 200, 4b = 380: b = 95, a = 85.
  EXPECT_NEAR(s.lengths[1], 85, 1e-9);
  EXPECT_NEAR(s.lengths[3], 95, 1e-9);
  EXPECT_NEAR(1 * (100 - s.lengths[1]), 3 * (100 - s.lengths[3]), 1e-9);
  // Not squeezed (λ = 0): the stiff springs keep their length, the others share the rest.
  p.total = 500;
  const SpringSolution t = SolveSprings(p);
  ExpectFeasible(p, t.lengths);
  EXPECT_DOUBLE_EQ(t.lengths[1], 100);
  EXPECT_DOUBLE_EQ(t.lengths[3], 100);
  EXPECT_DOUBLE_EQ(t.lengths[0], 150);
  // All zero: an even split.
  p.stiffness = {0, 0, 0, 0};
  p.total = 200;
  for (double v : SolveSprings(p).lengths) EXPECT_DOUBLE_EQ(v, 50);
}

TEST(SpringSolver, InfeasibleAndBrokenProblemsAreRefusedByName) {
  SpringProblem p;
  p.rest_lengths = {100, 100, 100};
  p.stiffness = {1, 1, 1};
  p.total = 100;
  p.min_length = 40;  // 3 · 40 > 100
  auto message = [](const SpringProblem& q) {
    try {
      SolveSprings(q);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(p).find("infeasible"), std::string::npos) << message(p);
  p.min_length = 10;
  p.stiffness = {1, -1, 1};
  EXPECT_NE(message(p).find("stiffness[1]"), std::string::npos);
  p.stiffness = {1, 1};
  EXPECT_NE(message(p).find("stiffnesses"), std::string::npos);
  p.stiffness = {1, 1, 1};
  p.rest_lengths[2] = 0;
  EXPECT_NE(message(p).find("rest_lengths[2]"), std::string::npos);
}

TEST(SpringSolver, SqueezingEvenlyStiffSpringsIsLinear) {
  SpringProblem p;
  p.rest_lengths.assign(8, 125.0);
  p.stiffness.assign(8, 2.0);
  p.total = 500;
  p.min_length = 5;
  for (double v : SolveSprings(p).lengths) EXPECT_NEAR(v, 62.5, 1e-12);
}

}  // namespace
}  // namespace lfd
