#include "lfd/display/display_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>
#include <random>

#include "lfd/display/display_json.h"
#include "lfd/util/json.h"

namespace lfd {
namespace {

// A calibrated-looking display: modules listed one by one with 3×4 projection matrices,
// small rotations and cubic warps, so that the general (non-generated) path is exercised.
Display CalibratedDisplay() {
  const Display base = LoadDisplayPreset("lfd72");
  nlohmann::json list = nlohmann::json::array();
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  for (int i = 0; i < base.num_modules(); i += 3) {
    const ModuleProjection& m = base.module(i);
    // Perturb: rotate a little about y and x, and warp by up to a few pixels.
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.01 * jitter(rng), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.01 * jitter(rng), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    Eigen::Matrix<double, 3, 4> p = m.pixel_from_display();
    Eigen::Matrix4d rot = Eigen::Matrix4d::Identity();
    rot.topLeftCorner<3, 3>() = r;
    Eigen::Matrix4d to_centre = Eigen::Matrix4d::Identity();
    to_centre.col(3).head<3>() = -m.centre();
    Eigen::Matrix4d back = Eigen::Matrix4d::Identity();
    back.col(3).head<3>() = m.centre();
    p = p * back * rot * to_centre * 3.7;  // arbitrary overall scale must not matter
    nlohmann::json rows = nlohmann::json::array();
    for (int row = 0; row < 3; ++row) rows.push_back({p(row, 0), p(row, 1), p(row, 2), p(row, 3)});
    std::vector<double> du(10), dv(10);
    for (int k = 1; k < 10; ++k) {
      du[k] = 1.5 * jitter(rng);
      dv[k] = 1.5 * jitter(rng);
    }
    list.push_back({{"resolution", {m.width(), m.height()}}, {"projection", rows},
                    {"warp", {{"u", du}, {"v", dv}}}});
  }
  nlohmann::json j = {{"name", "calibrated"},
                      {"screen", {{"width_mm", base.screen_width_mm()}, {"height_mm", base.screen_height_mm()}}},
                      {"modules", {{"list", list}}},
                      {"observer", {{"distance_mm", 2500.0}, {"height_mm", 100.0}}},
                      {"nodes", {{"modules_per_node", 4}}}};
  return DisplayFromJson(JsonValue::Parse(j.dump(), "calibrated.json"));
}

std::vector<Display> AllDisplays() {
  std::vector<Display> displays;
  for (const auto& name : DisplayPresetNames()) displays.push_back(LoadDisplayPreset(name));
  displays.push_back(CalibratedDisplay());
  return displays;
}

// Random pixels whose light reaches the screen.
template <typename F>
void ForRandomPixels(const Display& display, int count, uint32_t seed, F&& f) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick_module(0, display.num_modules() - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int done = 0;
  for (int tries = 0; done < count && tries < 50 * count; ++tries) {
    const int module = pick_module(rng);
    const ModuleProjection& m = display.module(module);
    const Eigen::Vector2d pixel(unit(rng) * m.width(), unit(rng) * m.height());
    const auto hit = TraceModulePixel(display, module, pixel);
    if (!hit) continue;
    SCOPED_TRACE(::testing::Message() << display.name() << " module " << module << " pixel ("
                                      << pixel.x() << ", " << pixel.y() << ") seed " << seed);
    f(module, pixel, *hit);
    ++done;
  }
  ASSERT_EQ(done, count) << display.name() << ": too few pixels reach the screen";
}

TEST(DisplayGeometry, RenderingRayStartsOnObserverLineAndPassesThroughScreenPoint) {
  for (const Display& display : AllDisplays()) {
    const Eigen::Vector3d v = display.observer();
    ForRandomPixels(display, 2000, 1, [&](int, const Eigen::Vector2d&, const ScreenHit& hit) {
      const Ray ray = RenderingRay(display, hit);
      EXPECT_NEAR(ray.origin.y(), v.y(), 1e-9);
      EXPECT_NEAR(ray.origin.z(), v.z(), 1e-9);
      EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-12);
      const double t = RayParameterAtZ(ray, 0.0);
      ASSERT_GT(t, 0.0);
      EXPECT_LT((ray.At(t) - hit.point).norm(), 1e-8);
      EXPECT_NEAR(hit.point.z(), 0.0, 1e-12);
      EXPECT_LE(std::abs(hit.point.x()), 0.5 * display.screen_width_mm() + 1e-6);
      EXPECT_LE(std::abs(hit.point.y()), 0.5 * display.screen_height_mm() + 1e-6);
    });
  }
}

// The row form at a point inside each pixel (pixel sampling) is the per-pixel form there.
TEST(DisplayGeometry, RowRaysAtAPointInsideThePixelAreThePixelsRays) {
  for (const Display& display : AllDisplays()) {
    const int module = display.num_modules() / 2;
    const int v = display.module(module).height() / 3;
    for (const Eigen::Vector2d within : {Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(1.0 / 6, 5.0 / 6), Eigen::Vector2d(0.9, 0.1)}) {
      Ray rays[64];
      int columns[64];
      const int n = RenderingRaysOfRow(display, module, v, 100, 164, rays, columns, within);
      ASSERT_GT(n, 0) << display.name();
      for (int i = 0; i < n; ++i) {
        const auto one = RenderingRayOfPixel(display, module, Eigen::Vector2d(columns[i], v) + within);
        ASSERT_TRUE(one) << display.name() << " column " << columns[i];
        EXPECT_LT((one->origin - rays[i].origin).norm(), 1e-9) << display.name() << " column " << columns[i];
        EXPECT_LT((one->direction - rays[i].direction).norm(), 1e-12) << display.name() << " column " << columns[i];
      }
    }
  }
}

TEST(DisplayGeometry, FullParallaxOriginIsWhereEmittedRayMeetsObserverLine) {
  const Display display = LoadDisplayPreset("lfd72");
  ForRandomPixels(display, 500, 2, [&](int, const Eigen::Vector2d&, const ScreenHit& hit) {
    const Ray ray = RenderingRay(display, hit);
    const Eigen::Vector3d dir = hit.EmittedDirection();
    const Eigen::Vector3d at_observer = hit.point + dir * (display.observer().z() / dir.z());
    EXPECT_NEAR(ray.origin.x(), at_observer.x(), 1e-8);
  });
}

TEST(DisplayGeometry, EtaZeroGivesSingleCentreOfProjection) {
  for (const std::string name : {"lfd72", "desk", "fov89"}) {
    DisplayDescription d = LoadDisplayPreset(name).spec();
    d.eta = 0.0;
    d.observer_x_mm = 37.0;
    d.generated.reset();  // keep the modules already built
    const Display display(d);
    const Eigen::Vector3d v = display.observer();
    ForRandomPixels(display, 1000, 3, [&](int, const Eigen::Vector2d&, const ScreenHit& hit) {
      EXPECT_LT((RenderingRay(display, hit).origin - v).norm(), 1e-9);
    });
  }
}

TEST(DisplayGeometry, MirroredModuleRaysAreReflectionsOfTheRealOnes) {
  int reflected = 0;
  for (const Display& display : AllDisplays()) {
    const double w = display.screen_width_mm();
    ForRandomPixels(display, 3000, 4, [&](int module, const Eigen::Vector2d& pixel,
                                          const ScreenHit& hit) {
      if (hit.fold == 0) return;
      ++reflected;
      const Eigen::Vector3d e = display.module(module).centre();
      const Eigen::Vector3d d = display.module(module).DirectionOfPixel(pixel);
      // The virtual module is the real one mirrored across the planes x = ±W/2, once per
      // reflection, and each reflection flips the direction's x.
      const bool odd = hit.fold % 2 != 0;
      EXPECT_NEAR(hit.emitter.x(), FoldX(e.x(), hit.fold, w), 1e-9);
      if (std::abs(hit.fold) == 1) {
        EXPECT_NEAR(hit.emitter.x(), w * hit.fold - e.x(), 1e-9);
      }
      EXPECT_NEAR(hit.emitter.y(), e.y(), 1e-12);
      EXPECT_NEAR(hit.emitter.z(), e.z(), 1e-12);
      const Eigen::Vector3d emitted = hit.EmittedDirection();
      EXPECT_LT((emitted - Eigen::Vector3d(odd ? -d.x() : d.x(), d.y(), d.z())).norm(), 1e-9);
      // The path touches a mirror plane once per reflection, between the module and the
      // screen, and every segment is the previous one reflected.
      const auto path = LightPath(display, module, pixel);
      ASSERT_EQ(path.size(), static_cast<size_t>(std::abs(hit.fold) + 2));
      for (size_t i = 1; i + 1 < path.size(); ++i) {
        EXPECT_NEAR(std::abs(path[i].x()), 0.5 * w, 1e-9);
        EXPECT_GT(path[i].z(), e.z());
        EXPECT_LT(path[i].z(), 0.0);
        const Eigen::Vector3d in = (path[i] - path[i - 1]).normalized();
        const Eigen::Vector3d out = (path[i + 1] - path[i]).normalized();
        EXPECT_LT((out - Eigen::Vector3d(-in.x(), in.y(), in.z())).norm(), 1e-9);
      }
    });
  }
  EXPECT_GT(reflected, 100) << "the test must see reflected light";
}

TEST(DisplayGeometry, ForwardThenInverseReturnsSameModuleAndPixel) {
  for (const Display& display : AllDisplays()) {
    ForRandomPixels(display, 2000, 5, [&](int module, const Eigen::Vector2d& pixel,
                                          const ScreenHit& hit) {
      // An eye on the emitted ray: the nearest module seen from there must be this one.
      const Eigen::Vector3d dir = hit.EmittedDirection();
      const Eigen::Vector3d eye = hit.point + dir * (display.observer().z() / dir.z());
      const auto samples = ModulesReachingEye(display, hit.point, eye, 3);
      ASSERT_FALSE(samples.empty());
      EXPECT_EQ(samples[0].module, module);
      EXPECT_EQ(samples[0].fold, hit.fold);
      EXPECT_NEAR(samples[0].pixel.x(), pixel.x(), 1e-6);
      EXPECT_NEAR(samples[0].pixel.y(), pixel.y(), 1e-6);
      EXPECT_NEAR(samples[0].angle_rad, 0.0, 1e-9);
      if (samples.size() > 1) {
        EXPECT_GT(std::abs(samples[1].angle_rad), 1e-6);
      }
    });
  }
}

TEST(DisplayGeometry, NeighbouringModulesAreOneAngularStepApart) {
  const Display display = LoadDisplayPreset("lfd72");
  const auto samples = ModulesReachingEye(display, Eigen::Vector3d(0, 0, 0),
                                          Eigen::Vector3d(0, 0, 2500), 2);
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_NEAR(std::abs(samples[0].angle_rad - samples[1].angle_rad) * 180 / M_PI, 0.8, 0.01);
}

TEST(DisplayGeometry, PixelsOffTheScreenAreRejected) {
  DisplayDescription d = LoadDisplayPreset("lfd72").spec();
  d.mirrors = false;
  d.generated.reset();
  const Display no_mirrors(d);
  // The outermost module's outer edge pixel would need a mirror.
  const ModuleProjection& m = no_mirrors.module(0);
  EXPECT_FALSE(TraceModulePixel(no_mirrors, 0, Eigen::Vector2d(0.5, 0.5 * m.height())).has_value());
  EXPECT_TRUE(TraceModulePixel(LoadDisplayPreset("lfd72"), 0, Eigen::Vector2d(0.5, 0.5 * m.height())).has_value());
  // Outside the viewport vertically misses the screen.
  EXPECT_FALSE(TraceModulePixel(no_mirrors, 36, Eigen::Vector2d(400, -20)).has_value());
  EXPECT_TRUE(ModulesReachingEye(no_mirrors, Eigen::Vector3d(1e4, 0, 0), Eigen::Vector3d(0, 0, 2500), 4).empty());
}

TEST(DisplayGeometry, FoldAndUnfoldAreInverse) {
  const double w = 1000.0;
  for (int fold = -2; fold <= 2; ++fold) {
    for (double x = -499; x <= 499; x += 124.75) {
      const double u = UnfoldX(x, fold, w);
      EXPECT_NEAR(FoldX(u, fold, w), x, 1e-12);
      EXPECT_EQ(std::lround(u / w), fold);
    }
  }
}

TEST(DisplaySpatialResolution, GrowsFromS0WithDepth) {
  for (const Display& display : AllDisplays()) {
    EXPECT_DOUBLE_EQ(display.SpatialResolutionMm(0.0), display.pixel_size_mm());
    const double phi = display.angular_resolution_deg() * M_PI / 180;
    EXPECT_NEAR(display.SpatialResolutionMm(-300.0),
                display.pixel_size_mm() + 600.0 * std::tan(phi / 2), 1e-12);
    EXPECT_GT(display.depth_budget_mm(), 0.0);
  }
}

TEST(DisplayNodes, NodeModuleRangesPartitionTheModules) {
  for (const Display& display : AllDisplays()) {
    int next = 0;
    for (int node = 0; node < display.num_nodes(); ++node) {
      const auto [first, last] = display.ModulesOfNode(node);
      EXPECT_EQ(first, next);
      EXPECT_GT(last, first);
      for (int m = first; m < last; ++m) EXPECT_EQ(display.NodeOfModule(m), node);
      next = last;
    }
    EXPECT_EQ(next, display.num_modules());
  }
}

}  // namespace
}  // namespace lfd
