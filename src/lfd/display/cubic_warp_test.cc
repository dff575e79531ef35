#include "lfd/display/cubic_warp.h"

#include <gtest/gtest.h>

#include <random>

namespace lfd {
namespace {

TEST(CubicWarp, InvertUndoesApply) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coeff(-3.0, 3.0), unit(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    CubicWarp w;
    for (int k = 0; k < 10; ++k) {
      w.du[k] = coeff(rng);
      w.dv[k] = coeff(rng);
    }
    ASSERT_GT(w.MinJacobianDeterminant(800, 600), 0.5);
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector2d ideal(unit(rng) * 800, unit(rng) * 600);
      const Eigen::Vector2d actual = w.Apply(ideal, 800, 600);
      EXPECT_LT((w.Invert(actual, 800, 600) - ideal).norm(), 1e-9) << "trial " << trial;
    }
  }
}

TEST(CubicWarp, IdentityAndJacobian) {
  CubicWarp w;
  EXPECT_TRUE(w.IsIdentity());
  EXPECT_EQ(w.Apply(Eigen::Vector2d(3, 4), 10, 10), Eigen::Vector2d(3, 4));
  w.du[1] = 5.0;  // u offset = 5·x, x = (u − 5)/5  →  du/du = 2
  EXPECT_FALSE(w.IsIdentity());
  EXPECT_NEAR(w.Jacobian(Eigen::Vector2d(1, 1), 10, 10)(0, 0), 2.0, 1e-12);
  w.du[1] = -6.0;  // folds over: du/du = 1 − 6/5 < 0
  EXPECT_LT(w.MinJacobianDeterminant(10, 10), 0.0);
}

}  // namespace
}  // namespace lfd
