#include <gtest/gtest.h>

#include <random>

#include "lfd/geometry/piecewise_linear.h"
#include "lfd/geometry/ray.h"
#include "lfd/geometry/rigid3.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

TEST(Rigid3d, ComposeAndInverse) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 100; ++i) {
    const Rigid3d b_from_a(Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)),
                           Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const Rigid3d c_from_b(Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)),
                           Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    EXPECT_LT(((c_from_b * b_from_a) * p - c_from_b * (b_from_a * p)).norm(), 1e-12);
    EXPECT_LT((b_from_a.Inverse() * (b_from_a * p) - p).norm(), 1e-12);
    const Sim3d s(2.5, b_from_a.rotation, b_from_a.translation);
    EXPECT_LT((s.Inverse() * (s * p) - p).norm(), 1e-12);
  }
}

TEST(Rotation, YawTurnsForwardTowardsPlusX) {
  const Eigen::Matrix3d r = RotationFromYawPitchRollDeg(90, 0, 0);
  EXPECT_LT((r * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 1e-12);
}

TEST(Ray, ParameterAtZ) {
  const Ray ray{Eigen::Vector3d(0, 0, -10), Eigen::Vector3d(0, 0, 1)};
  EXPECT_DOUBLE_EQ(RayParameterAtZ(ray, 0.0), 10.0);
  EXPECT_LT(RayParameterAtZ(Ray{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()}, 1.0), 0.0);
}

TEST(PiecewiseLinearMap, EvaluatesInvertsAndExtends) {
  const PiecewiseLinearMap f({0, 1, 3}, {0, 2, 3});
  EXPECT_DOUBLE_EQ(f(0.5), 1.0);
  EXPECT_DOUBLE_EQ(f(2.0), 2.5);
  EXPECT_DOUBLE_EQ(f(4.0), 3.5);    // extended slope 0.5
  EXPECT_DOUBLE_EQ(f(-1.0), -2.0);  // extended slope 2
  for (double x = -2; x < 5; x += 0.37) EXPECT_NEAR(f.Inverse(f(x)), x, 1e-12);
  EXPECT_DOUBLE_EQ(f.Slope(2.0), 0.5);
  EXPECT_THROW(PiecewiseLinearMap({0, 0}, {0, 1}), InputError);
  EXPECT_THROW(PiecewiseLinearMap({0}, {0}), InputError);
  EXPECT_THROW(PiecewiseLinearMap({0, 1}, {1, 0}), InputError);
}

}  // namespace
}  // namespace lfd
