#include "lfd/interact/touch.h"

#include <gtest/gtest.h>

#include "lfd/display/display_json.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

struct Frames {
  explicit Frames(TouchDetector d) : detector(std::move(d)) {}
  TouchDetector detector;
  double t = 0;
  std::vector<std::pair<double, int>> touches;
  // `seconds` of 100 Hz frames at `tip` (none: no hand).
  void Hold(double seconds, const std::optional<Eigen::Vector3d>& tip) {
    for (const double end = t + seconds; t < end - 1e-9; t += 0.01) {
      if (const auto k = detector.Update(t, tip)) touches.emplace_back(t, *k);
    }
  }
};

const Display& Desk() {
  static const Display d = LoadDisplayPreset("desk");
  return d;
}

TEST(Touch, ADwellInsideTheSphereOfConfusionIsOneTouch) {
  const Eigen::Vector3d a(0, 0, 40), b(100, 0, 0);
  Frames f{TouchDetector(Desk(), {a, b})};
  // The radius follows s(z): wider in front of the screen than on it.
  EXPECT_GT(f.detector.Radius(0), f.detector.Radius(1));
  EXPECT_NEAR(f.detector.Radius(1), Desk().SpatialResolutionMm(0) / 2 + 15, 1e-12);
  f.Hold(0.3, Eigen::Vector3d(0, 0, 120));             // far
  f.Hold(0.8, a + Eigen::Vector3d(10, 0, 0));          // inside (10 mm off, within the margin) for 0.8 s
  ASSERT_EQ(f.touches.size(), 1u);                     // once per dwell
  EXPECT_EQ(f.touches[0].second, 0);
  EXPECT_NEAR(f.touches[0].first, 0.3 + 0.5, 0.011);   // 0.5 s after entering
  f.Hold(0.2, std::nullopt);
  f.Hold(0.6, b + Eigen::Vector3d(0, 5, 5));
  ASSERT_EQ(f.touches.size(), 2u);
  EXPECT_EQ(f.touches[1].second, 1);
}

TEST(Touch, LeavingOrALongDropoutBreaksTheDwellAShortOneDoesNot) {
  const Eigen::Vector3d a(0, 0, 20);
  Frames leave{TouchDetector(Desk(), {a})};
  leave.Hold(0.3, a);
  leave.Hold(0.05, a + Eigen::Vector3d(0, 60, 0));  // out
  leave.Hold(0.3, a);
  EXPECT_TRUE(leave.touches.empty());
  Frames short_gap{TouchDetector(Desk(), {a})};
  short_gap.Hold(0.3, a);
  short_gap.Hold(0.05, std::nullopt);  // 50 ms without a hand
  short_gap.Hold(0.3, a);
  ASSERT_EQ(short_gap.touches.size(), 1u);
  EXPECT_NEAR(short_gap.touches[0].first, 0.5, 0.011);
  Frames long_gap{TouchDetector(Desk(), {a})};
  long_gap.Hold(0.3, a);
  long_gap.Hold(0.3, std::nullopt);  // 300 ms without a hand
  long_gap.Hold(0.3, a);
  EXPECT_TRUE(long_gap.touches.empty());
  // Time running backwards, bad options: named.
  TouchDetector d(Desk(), {a});
  d.Update(1.0, a);
  EXPECT_THROW(d.Update(0.5, a), InputError);
  TouchOptions bad;
  bad.dwell_s = 0;
  EXPECT_THROW(TouchDetector(Desk(), {a}, bad), InputError);
  EXPECT_THROW(TouchDetector(Desk(), {}), InputError);
}

}  // namespace
}  // namespace lfd
