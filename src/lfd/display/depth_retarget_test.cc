#include "lfd/display/depth_retarget.h"

#include <gtest/gtest.h>

#include <random>

#include "lfd/display/display_json.h"
#include "lfd/display/placement.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

const Eigen::Vector3d kCentre(0.0, 100.0, 2500.0);

DepthRetarget Squeeze() {
  // A deep placed range squeezed into ±500 mm, near clusters kept, far ones compressed.
  return DepthRetarget(PiecewiseLinearMap({-1500, -600, 0, 900}, {-500, -350, 0, 500}), kCentre);
}

TEST(DepthRetarget, ForwardAndInverseAreExactAndKeepTheCentralView) {
  const DepthRetarget r = Squeeze();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-800, 800), z(-2500, 1200);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p(x(rng), x(rng) * 0.5, z(rng));
    const Eigen::Vector3d q = r.DisplayFromPlaced(p);
    EXPECT_NEAR(q.z(), r.DisplayZ(p.z()), 1e-9);
    EXPECT_LT((r.PlacedFromDisplay(q) - p).norm(), 1e-9) << p.transpose();
    // Same direction from the central observer: the central view is unchanged.
    EXPECT_LT(((q - kCentre).normalized() - (p - kCentre).normalized()).norm(), 1e-12);
  }
}

TEST(DepthRetarget, SegmentsFollowThePreimageOfADisplayRayWithinTheTolerance) {
  const DepthRetarget r = Squeeze();
  const double tolerance = 0.1;
  std::vector<DepthRetarget::Segment> segments;
  for (double x : {0.0, 400.0, -1200.0}) {
    Ray ray;
    ray.origin = Eigen::Vector3d(x, 100, 2500);
    ray.direction = Eigen::Vector3d(-0.3 - x / 2500, -0.05, -1).normalized();
    r.PlacedSegments(ray, tolerance, &segments);
    ASSERT_GE(segments.size(), x == 0.0 ? 1u : 2u);
    if (x == 0.0) {
      EXPECT_EQ(segments.size(), 1u);  // a line through C maps onto itself
    }
    EXPECT_TRUE(std::isinf(segments.back().t_max));
    for (size_t s = 0; s < segments.size(); ++s) {
      const auto& seg = segments[s];
      if (s + 1 < segments.size()) {
        EXPECT_LT((seg.ray.At(seg.t_max) - segments[s + 1].ray.origin).norm(), 1e-6);
      }
      // A chord point against the curve's point at the same placed depth.
      for (double f : {0.0, 0.25, 0.5, 0.75, 1.0}) {
        const Eigen::Vector3d c = seg.ray.At(std::isinf(seg.t_max) ? 300.0 * f : seg.t_max * f);
        const double zd = r.DisplayZ(c.z());
        const Eigen::Vector3d p = r.PlacedFromDisplay(ray.At(RayParameterAtZ(ray, zd)));
        if (std::isinf(seg.t_max)) {  // the tail runs along the asymptote: the display ray's direction
          EXPECT_LT((seg.ray.direction - ray.direction).norm(), 1e-12);
        } else {
          EXPECT_LT((c - p).norm(), tolerance * 1.001) << "x = " << x << " segment " << s << " at " << f;
        }
      }
    }
  }
}

TEST(DepthRetarget, JsonRoundTripAndBadFilesNamed) {
  const DepthRetarget r = Squeeze();
  const DepthRetarget back = DepthRetarget::FromJson(JsonValue::Parse(r.ToJson().dump(), "retarget.json"));
  EXPECT_EQ(back.map().xs(), r.map().xs());
  EXPECT_EQ(back.map().ys(), r.map().ys());
  EXPECT_EQ(back.centre(), r.centre());
  auto error = [](const std::string& text) {
    try {
      DepthRetarget::FromJson(JsonValue::Parse(text, "retarget.json"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(R"({"placed_z":[0,-1],"display_z":[0,1],"centre":[0,0,2500]})").find("placed_z[1]"),
            std::string::npos);
  EXPECT_NE(error(R"({"placed_z":[0,1,2],"display_z":[0,1],"centre":[0,0,2500]})").find("display_z"),
            std::string::npos);
  EXPECT_NE(error(R"({"placed_z":[0,1],"display_z":[0,1],"centre":[0,0,0.5]})").find("centre"), std::string::npos);
  EXPECT_NE(error(R"({"placed_z":[0,1],"display_z":[0,1],"centre":[0,0,9],"x":1})").find("x"), std::string::npos);
}

TEST(Placement, PlacedFrameFillsTheScreenAndKeepsTheCentre) {
  const Display d = LoadDisplayPreset("lfd72");
  RegionOfInterest roi;
  roi.centre = Eigen::Vector3d(0, 1, -6);
  roi.extents = Eigen::Vector3d(9, 4.5, 10.5);
  const Sim3d fit = DisplayFromWorld(roi, d, 0.1, 0.0), placed = PlacedFromWorld(roi, d, 0.1, 0.0);
  EXPECT_NEAR(placed.scale, std::min(d.screen_width_mm() / 9, d.screen_height_mm() / 4.5), 1e-9);
  EXPECT_NEAR(fit.scale, d.depth_budget_mm() / 10.5, 1e-9);  // today's: the depth decides
  EXPECT_LT(((placed * roi.centre) - (fit * roi.centre)).norm(), 1e-9);
  const auto [lo, hi] = RoiDepthRange(roi, placed);
  EXPECT_NEAR(hi - lo, 10.5 * placed.scale, 1e-9);
}

}  // namespace
}  // namespace lfd
