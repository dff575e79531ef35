#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>

#include <opencv2/imgproc.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/depth_retarget.h"
#include "lfd/display/display_json.h"
#include "lfd/emulate/metrics.h"
#include "lfd/lightfield/all_in_focus.h"
#include "lfd/lightfield/census.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/mesh_builders.h"
#include "lfd/scene/procedural_textures.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

// The census code of one pixel, straight from the definition.
uint64_t NaiveCensus(const cv::Mat& g, int x, int y, int ww, int wh) {
  auto at = [&](int xx, int yy) { return g.at<uint8_t>(std::clamp(yy, 0, g.rows - 1), std::clamp(xx, 0, g.cols - 1)); };
  uint64_t code = 0;
  int bit = 0;
  for (int dy = -wh / 2; dy <= wh / 2; ++dy) {
    for (int dx = -ww / 2; dx <= ww / 2; ++dx) {
      if (dx == 0 && dy == 0) continue;
      if (at(x + dx, y + dy) < at(x, y)) code |= uint64_t{1} << bit;
      ++bit;
    }
  }
  return code;
}

TEST(Census, SimdCodesMatchTheDefinition) {
  std::mt19937 rng(7);
  cv::Mat g(23, 37, CV_8UC1);  // widths that are not multiples of 16 exercise the scalar tail
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) g.at<uint8_t>(y, x) = static_cast<uint8_t>(rng() % 7 * 40);
  for (auto [ww, wh] : {std::pair{3, 3}, {7, 7}, {9, 7}, {5, 13}, {1, 3}}) {
    CensusImage c;
    CensusTransform(g, ww, wh, &c);
    for (int y = 0; y < g.rows; ++y)
      for (int x = 0; x < g.cols; ++x)
        ASSERT_EQ(c.at(x, y), NaiveCensus(g, x, y, ww, wh)) << ww << "×" << wh << " at " << x << "," << y;
  }
  CensusImage c;
  EXPECT_THROW(CensusTransform(g, 4, 3, &c), InputError);
  EXPECT_THROW(CensusTransform(g, 9, 9, &c), InputError);  // 80 bits
  EXPECT_EQ(HammingDistance(0, ~uint64_t{0}), 64);
  EXPECT_EQ(HammingDistance(0b1011, 0b0110), 3);
  EXPECT_EQ(Popcount64<false>(0xF0F0), 8);
}

// Fronto-parallel planes with fine noise texture (features of a few camera pixels), placed
// like `layers` (world m × 996 = display mm, world z = 0 on the screen). Each plane is
// {centre, half width, half height}; the first one drawn is the one in front.
struct Plane {
  Eigen::Vector3d centre;
  double half_width, half_height;
  double tile = 0.2;  // m of plane per half texture tile (features of a few camera pixels at 2–3 m)
};
Scene TexturedPlanes(const std::vector<Plane>& planes) {
  Scene s;
  s.name = "textured-planes";
  s.viewpoint = Eigen::Vector3d(0, 0, 2.0);
  s.roi.centre = Eigen::Vector3d(0, 0, 0);
  s.roi.extents = Eigen::Vector3d(1.6, 0.9, 0.8);
  s.lighting.direction_to_light = Eigen::Vector3d(0, 0, 1);
  for (size_t i = 0; i < planes.size(); ++i) {
    const Plane& p = planes[i];
    s.textures.push_back(MakeNoiseTexture(fmt::format("noise{}", i), 256,
                                          Eigen::Vector3f(0.1f, 0.15f, 0.3f) * static_cast<float>(i + 1),
                                          Eigen::Vector3f(0.95f, 0.9f, 0.7f), 70 + static_cast<uint32_t>(i), 24, 3));
    Mesh m = MakeQuad(fmt::format("plane{}", i), p.centre, Eigen::Vector3d(p.half_width, 0, 0),
                      Eigen::Vector3d(0, p.half_height, 0), p.half_width / p.tile, p.half_height / p.tile);
    m.texture = static_cast<int>(i);
    m.object_id = static_cast<int>(i) + 1;
    s.meshes.push_back(std::move(m));
  }
  return s;
}

// A scene ray traced for lfd72 by linear18 cameras on the observer line, with the ground truth
// of a few modules.
struct SweepSetup {
  Display display = LoadDisplayPreset("lfd72");
  Scene scene;
  Rig rig;
  Sim3d display_from_world;
  std::vector<cv::Mat> cameras;

  explicit SweepSetup(const std::string& scene_name, int cameras_count = 18)
      : SweepSetup(MakeBuiltinScene(scene_name), cameras_count) {}
  explicit SweepSetup(Scene s, int cameras_count = 18) : scene(std::move(s)) {
    Rig r = LoadRigPreset("linear18");
    if (cameras_count != 18) {
      LinearRigOptions o;
      o.count = cameras_count;
      o.baseline = 1.5;
      o.distance = 1.6;
      o.width = 640;
      o.height = 480;
      o.fov_deg = 55;
      r = MakeLinearRig("test", o);
    }
    rig = PlaceRigOnObserverLine(r, scene, display);
    display_from_world = DisplayFromWorld(scene, display);
    const RayTracer tracer(scene, Sim3d());
    for (const Camera& c : rig.cameras) cameras.push_back(RenderCamera(tracer, c).colour);
  }
  ConversionGeometry Geometry() const { return {&display, &rig, display_from_world}; }
  RenderedImage Truth(int m) const {
    const RayTracer tracer(scene, display_from_world);
    return RenderModule(tracer, display, m);
  }
};

// Share of the rays with a finite true depth whose estimate is within `tolerance` mm.
double ShareWithin(const cv::Mat& estimate, const cv::Mat& truth, double tolerance, const cv::Mat& mask = cv::Mat()) {
  int64_t n = 0, ok = 0;
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      const float t = truth.at<float>(y, x);
      if (!std::isfinite(t) || (!mask.empty() && !mask.at<uint8_t>(y, x))) continue;
      ++n;
      if (std::abs(estimate.at<float>(y, x) - t) <= tolerance) ++ok;
    }
  }
  return n ? static_cast<double>(ok) / n : 0.0;
}


struct Swept {
  DepthSweepResult result;
  RenderedImage truth;
  double step = 0;
};
Swept SweepModule(const SweepSetup& s, int m, const AllInFocusOptions& options = {}) {
  AllInFocusConverter converter(s.Geometry(), m, m + 1, options);
  converter.Prepare(s.cameras);
  Swept w;
  converter.Convert(m, &w.result);
  w.truth = s.Truth(m);
  w.step = (converter.depth_max_mm() - converter.depth_min_mm()) / (converter.options().sweep.planes - 1);
  return w;
}

TEST(AllInFocus, RecoversTexturedPlanesAtKnownDepthsWithinOnePlaneStep) {
  for (double z : {0.24, 0.0, -0.3}) {  // display z ≈ +239, 0, −299 mm
    const SweepSetup s(TexturedPlanes({{Eigen::Vector3d(0, 0, z), 1.4, 0.8}}), 8);
    const int m = 36;
    const Swept w = SweepModule(s, m);
    const double ok = ShareWithin(w.result.depth, w.truth.depth, w.step);
    const ImageMetrics aif = CompareImages(w.truth.colour, w.result.colour);
    std::printf("plane at world z %.2f: %.1f%% of rays within one plane step (%.1f mm), PSNR %.2f dB\n", z, 100 * ok,
                w.step, aif.psnr_db);
    EXPECT_GT(ok, 0.95) << "plane at world z " << z;
    // Level 0 interpolating where the coarse rays agree: fewer rays within a step, the
    // picture a little below (lfd72's depth of field hides it on the display).
    AllInFocusOptions fast;
    fast.sweep.smooth_interpolation = true;
    const Swept f = SweepModule(s, m, fast);
    const double fast_ok = ShareWithin(f.result.depth, f.truth.depth, f.step);
    const ImageMetrics fast_aif = CompareImages(f.truth.colour, f.result.colour);
    std::printf("  interpolated: %.1f%% within one plane step, PSNR %.2f dB\n", 100 * fast_ok, fast_aif.psnr_db);
    EXPECT_GT(fast_ok, 0.9) << "plane at world z " << z;
    // A plane: most rays' coarse rays agree, and the result says how many were interpolated.
    EXPECT_GT(f.result.interpolated_rays, static_cast<int64_t>(f.result.depth.total() / 2)) << "plane at world z " << z;
    EXPECT_EQ(w.result.interpolated_rays, 0);
    EXPECT_GT(fast_aif.psnr_db, aif.psnr_db - 2.5) << "plane at world z " << z;
  }
}

TEST(AllInFocus, KeepsTheOcclusionEdgeOfAPlaneInFront) {
  // A plane 650 mm in front of a wall: its silhouette must stay where it is (no fattening of
  // the foreground onto the wall, no wall inside it).
  const SweepSetup s(TexturedPlanes({{Eigen::Vector3d(-0.1, 0.0, 0.25), 0.25, 0.3}, {Eigen::Vector3d(0, 0, -0.4), 1.4, 0.8}}));
  const int m = 36;
  const Swept w = SweepModule(s, m);
  const float front = 0.25f * 996.2f;
  int64_t truth_front = 0, found_front = 0, fattened = 0;
  for (int y = 0; y < w.truth.depth.rows; ++y) {
    for (int x = 0; x < w.truth.depth.cols; ++x) {
      const bool t = std::abs(w.truth.depth.at<float>(y, x) - front) < 10;
      const bool e = std::abs(w.result.depth.at<float>(y, x) - front) <= 2 * w.step + 5;
      truth_front += t;
      found_front += t && e;
      fattened += e && !t;
    }
  }
  const ConversionTable table = ConversionTable::Build(s.Geometry(), m, m + 1);
  const ImageMetrics plain = CompareImages(w.truth.colour, ConvertModule(table, m, s.cameras));
  const ImageMetrics aif = CompareImages(w.truth.colour, w.result.colour);
  std::printf("occlusion edge: %.1f%% of the front plane found, %.2f%% of it added beside it; PSNR all-in-focus %.2f "
              "dB, plain %.2f dB\n",
              100.0 * found_front / truth_front, 100.0 * fattened / truth_front, aif.psnr_db, plain.psnr_db);
  EXPECT_GT(truth_front, 10000);
  EXPECT_GT(found_front, truth_front * 95 / 100);
  EXPECT_LT(fattened, truth_front * 5 / 100);
  EXPECT_GT(aif.psnr_db, plain.psnr_db + 2.0);
}

TEST(DepthSweep, InverseDepthPlanesAreEvenInDisparityAndExactAtTheEnds) {
  const SweepSetup s("layers", 4);
  const DisplayDepthToScene mapping(s.display_from_world.Inverse());
  const ModuleRays rays(s.display, 36, 8);
  DepthSweepOptions o;
  o.levels = 2;
  o.planes = 32;
  const double origin = 2500;
  const DepthSweepPlan plan(rays, mapping, s.rig, -3000, 400, o, PlaneSpacing{origin});
  for (int level : {0, 1}) {
    const int n = plan.PlanesAt(level);
    EXPECT_EQ(plan.PlaneDepth(level, 0), -3000);
    EXPECT_EQ(plan.PlaneDepth(level, n - 1), 400);
    const double step = 1 / (origin - plan.PlaneDepth(level, 1)) - 1 / (origin - plan.PlaneDepth(level, 0));
    for (int k = 1; k < n; ++k) {
      const double d = 1 / (origin - plan.PlaneDepth(level, k)) - 1 / (origin - plan.PlaneDepth(level, k - 1));
      EXPECT_NEAR(d, step, 1e-12) << "level " << level << " plane " << k;
    }
  }
  // Far planes farther apart than near ones; linear spacing unchanged.
  EXPECT_GT(plan.PlaneDepth(0, 1) - plan.PlaneDepth(0, 0), 5 * (plan.PlaneDepth(0, 31) - plan.PlaneDepth(0, 30)));
  const DepthSweepPlan linear(rays, mapping, s.rig, -3000, 400, o);
  EXPECT_DOUBLE_EQ(linear.PlaneDepth(0, 10), -3000 + 3400.0 * 10 / 31);
  // An origin within or before the range is refused.
  EXPECT_THROW(DepthSweepPlan(rays, mapping, s.rig, -3000, 400, o, PlaneSpacing{300.0}), InputError);
}

// A textured wall 3 m behind the screen, far outside lfd72's comfortable ±500 mm, behind a
// plane in front: the range comes from the scene (the wall's depth swept, its depth found),
// where the display's range would clamp it to −500 mm and take the wrong camera pixels.
TEST(AllInFocus, TheSweptRangeComesFromTheSceneAndReachesADeepBackdrop) {
  const double wall_z = -3.0;  // world m; display ≈ −2990 mm
  const SweepSetup s(TexturedPlanes({{Eigen::Vector3d(0.3, 0.0, 0.2), 0.3, 0.3}, {Eigen::Vector3d(0, 0, wall_z), 6.0, 3.5, 1.5}}), 8);
  const int m = 36;
  AllInFocusConverter converter(s.Geometry(), m, m + 1, AllInFocusOptions());
  converter.Prepare(s.cameras);
  ASSERT_TRUE(converter.scene_depth_range().has_value());
  const double wall = wall_z * s.display_from_world.scale;
  std::printf("scene range %.0f … %.0f mm from %d rays (wall at %.0f mm): swept %.0f … %.0f mm in %d planes\n",
              converter.scene_depth_range()->depth_min, converter.scene_depth_range()->depth_max,
              converter.scene_depth_range()->rays, wall, converter.depth_min_mm(), converter.depth_max_mm(),
              converter.planes());
  EXPECT_NEAR(converter.scene_depth_range()->depth_min, wall, 150);
  EXPECT_LE(converter.depth_min_mm(), wall + 150);
  EXPECT_EQ(converter.depth_max_mm(), s.display.comfortable_front_mm());
  EXPECT_GT(converter.planes(), 128);
  DepthSweepResult r;
  converter.Convert(m, &r);
  const RenderedImage truth = s.Truth(m);
  cv::Mat on_wall = cv::abs(truth.depth - wall) < 50;
  const double share = ShareWithin(r.depth, truth.depth, 0.05 * std::abs(wall), on_wall);
  // Without the scene's range: every wall ray at the range's end, −500 mm.
  AllInFocusOptions display_range;
  display_range.scene_range = false;
  AllInFocusConverter clamped(s.Geometry(), m, m + 1, display_range);
  clamped.Prepare(s.cameras);
  DepthSweepResult rc;
  clamped.Convert(m, &rc);
  const ImageMetrics wide = CompareImages(truth.colour, r.colour), narrow = CompareImages(truth.colour, rc.colour);
  std::printf("wall rays within 5%%: %.1f%%; PSNR %.2f dB against %.2f dB with the display's range\n", 100 * share,
              wide.psnr_db, narrow.psnr_db);
  EXPECT_GT(share, 0.8);
  EXPECT_GT(wide.psnr_db, narrow.psnr_db + 1.0);
  EXPECT_FALSE(clamped.scene_depth_range().has_value());
  EXPECT_EQ(clamped.depth_min_mm(), -s.display.comfortable_back_mm());
  // An end the options give is kept, and so is the plane count for it.
  AllInFocusOptions given;
  given.depth_min_mm = -2000;
  AllInFocusConverter bounded(s.Geometry(), m, m + 1, given);
  bounded.Prepare(s.cameras);
  EXPECT_EQ(bounded.depth_min_mm(), -2000);
  EXPECT_EQ(bounded.depth_max_mm(), s.display.comfortable_front_mm());
  EXPECT_EQ(bounded.planes(), given.sweep.planes);
}

TEST(AllInFocus, UntexturedCamerasGiveFiniteDepthAndTheirColour) {
  const SweepSetup s("layers", 6);
  std::vector<cv::Mat> flat;
  for (const cv::Mat& c : s.cameras) flat.emplace_back(c.size(), CV_8UC3, cv::Scalar(90, 120, 150));
  const int m = 36;
  AllInFocusConverter converter(s.Geometry(), m, m + 1, AllInFocusOptions());
  converter.Prepare(flat);
  DepthSweepResult r;
  converter.Convert(m, &r);
  int64_t rays = 0, exact = 0, nan = 0;
  for (int y = 0; y < r.depth.rows; ++y) {
    for (int x = 0; x < r.depth.cols; ++x) {
      const float z = r.depth.at<float>(y, x);
      if (std::isnan(z)) ++nan;
      if (!std::isfinite(z)) continue;
      ++rays;
      EXPECT_GE(z, converter.depth_min_mm());
      EXPECT_LE(z, converter.depth_max_mm());
      if (r.colour.at<cv::Vec3b>(y, x) == cv::Vec3b(90, 120, 150)) ++exact;
    }
  }
  EXPECT_EQ(nan, 0);
  EXPECT_GT(rays, static_cast<int64_t>(r.depth.total() / 2));
  EXPECT_GT(exact, rays * 99 / 100);
}

TEST(AllInFocus, SameInputGivesBitIdenticalOutputForAnyThreadCount) {
  const SweepSetup s("default", 6);
  const int m = 30;
  std::vector<DepthSweepResult> results;
  for (int threads : {1, 2, 3}) {
    SetNumThreads(threads);
    AllInFocusConverter converter(s.Geometry(), m, m + 1, AllInFocusOptions());
    converter.Prepare(s.cameras);
    results.emplace_back();
    converter.Convert(m, &results.back());
  }
  SetNumThreads(0);
  for (size_t k = 1; k < results.size(); ++k) {
    EXPECT_EQ(cv::norm(results[0].colour, results[k].colour, cv::NORM_INF), 0.0);
    EXPECT_EQ(std::memcmp(results[0].depth.data, results[k].depth.data, results[0].depth.total() * 4), 0);
  }
}

// The portable, AVX2 and AVX-512 kernels (sweep_kernels.h) give the same module, depth and
// cost to the bit, straight and through a retargeting function.
TEST(AllInFocus, EveryInstructionSetGivesBitIdenticalOutput) {
  const SweepSetup s("default", 6);
  const int m = 30;
  const SweepIsa best = BestSweepIsa();
  for (const bool retarget : {false, true}) {
    std::vector<DepthSweepResult> results;
    for (SweepIsa isa : {SweepIsa::kPortable, SweepIsa::kAvx2, SweepIsa::kAvx512}) {
      if (isa > best) continue;
      SetSweepIsa(isa);
      AllInFocusConverter converter(s.Geometry(), m, m + 1, AllInFocusOptions());
      if (retarget) {
        converter.SetRetarget(DepthRetarget(PiecewiseLinearMap({-800.0, 0.0, 400.0}, {-300.0, 0.0, 150.0}),
                                            s.display.observer()));
      }
      converter.Prepare(s.cameras);
      results.emplace_back();
      converter.Convert(m, &results.back());
    }
    SetSweepIsa(best);
    for (size_t k = 1; k < results.size(); ++k) {
      EXPECT_EQ(cv::norm(results[0].colour, results[k].colour, cv::NORM_INF), 0.0) << "path " << k;
      EXPECT_EQ(std::memcmp(results[0].depth.data, results[k].depth.data, results[0].depth.total() * 4), 0) << k;
      EXPECT_EQ(std::memcmp(results[0].cost.data, results[k].cost.data, results[0].cost.total() * 4), 0) << k;
    }
  }
}

// Retargeting's radial form (cameras chosen once per ray, along the preimage's tangent at the
// screen; σ per plane) against choosing the cameras again at every candidate, as before issue
// 27 and about 10× slower: both
// against the ray tracer's depth through the same function, on `layers` (planes at known depths)
// squeezed into half the display's depth.
class PerCandidateCameras : public DepthToScene {
 public:
  explicit PerCandidateCameras(const DepthToScene& radial) : radial_(radial) {}
  Eigen::Vector4d ScenePoint(const Ray& ray, double depth) const override { return radial_.ScenePoint(ray, depth); }

 private:
  const DepthToScene& radial_;
};

TEST(AllInFocus, RetargetedSweepFindsTheRetargetedDepthAsWellAsPerCandidateCameras) {
  const SweepSetup s("layers");
  const Sim3d placed_from_world = PlacedFromWorld(s.scene, s.display);
  const DepthRetarget f(PiecewiseLinearMap({-900.0, 0.0, 600.0}, {-450.0, 0.0, 300.0}), s.display.observer());
  const int m = 36;
  const ModuleRays rays(s.display, m);
  const RetargetedDepthToScene radial(placed_from_world.Inverse(), f);
  const PerCandidateCameras per_candidate(radial);
  const double z0 = -s.display.comfortable_back_mm(), z1 = s.display.comfortable_front_mm();
  CameraPyramids pyramids;
  pyramids.Build(s.rig, s.cameras, DepthSweepOptions());
  const RayTracer tracer(s.scene, placed_from_world);
  RetargetedTracing retargeted;
  retargeted.retarget = &f;
  const RenderedImage truth = RenderModule(tracer, s.display, m, retargeted);
  const double step = (z1 - z0) / (DepthSweepOptions().planes - 1);
  double share[2];
  for (int k = 0; k < 2; ++k) {
    const DepthSweepPlan plan(rays, k == 0 ? static_cast<const DepthToScene&>(radial) : per_candidate, s.rig, z0, z1,
                              DepthSweepOptions());
    DepthSweepResult r;
    plan.Sweep(pyramids, &r);
    share[k] = ShareWithin(r.depth, truth.depth, 2 * step);
  }
  std::printf("layers through a function halving its depth: %.1f%% of rays within two plane steps with cameras chosen "
              "once per ray, %.1f%% choosing them per candidate\n",
              100 * share[0], 100 * share[1]);
  EXPECT_GT(share[0], 0.85);
  EXPECT_GT(share[0], share[1] - 0.03);  // 92.3% against 93.9% (2026-12-21)
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AllInFocus, BadOptionsAreRefusedNamingTheOption) {
  const SweepSetup s("layers", 4);
  auto convert = [&](const AllInFocusOptions& o) {
    return ErrorOf([&] { AllInFocusConverter(s.Geometry(), 0, 1, o); });
  };
  AllInFocusOptions o;
  o.sweep.levels = 0;
  EXPECT_THAT(convert(o), HasSubstr("levels = 0"));
  o = AllInFocusOptions();
  o.sweep.levels = 11;  // 800×600 modules allow 9 levels
  o.sweep.planes = 4096;
  EXPECT_THAT(convert(o), HasSubstr("levels = 11"));
  o = AllInFocusOptions();
  o.sweep.planes = 8;  // 4 levels need 16 planes
  EXPECT_THAT(convert(o), HasSubstr("planes = 8"));
  o = AllInFocusOptions();
  o.depth_min_mm = 100;
  o.depth_max_mm = 100;
  EXPECT_THAT(convert(o), HasSubstr("depth range is empty"));
  o = AllInFocusOptions();
  o.sweep.census_width = 6;
  EXPECT_THAT(convert(o), HasSubstr("census_width"));
  o = AllInFocusOptions();
  o.sweep.cameras = 1;
  EXPECT_THAT(convert(o), HasSubstr("cameras = 1"));
  o = AllInFocusOptions();
  o.sweep.finest_level = 4;
  EXPECT_THAT(convert(o), HasSubstr("finest_level = 4"));
  // From a file: unknown keys and bad values name the file and the key.
  EXPECT_THAT(ErrorOf([] { AllInFocusOptionsFromJson(JsonValue::Parse(R"({"level": 3})", "opts.json")); }),
              HasSubstr("level"));
  EXPECT_THAT(ErrorOf([] { AllInFocusOptionsFromJson(JsonValue::Parse(R"({"planes": "many"})", "opts.json")); }),
              HasSubstr("opts.json"));
  EXPECT_THAT(ErrorOf([] { AllInFocusOptionsFromJson(JsonValue::Parse(R"({"depth_min_mm": 5, "depth_max_mm": -5})", "o.json")); }),
              HasSubstr("depth_min_mm"));
  const AllInFocusOptions read =
      AllInFocusOptionsFromJson(JsonValue::Parse(R"({"levels": 3, "planes": 64, "depth_min_mm": -300})", "o.json"));
  EXPECT_EQ(read.sweep.levels, 3);
  EXPECT_EQ(read.sweep.planes, 64);
  EXPECT_EQ(*read.depth_min_mm, -300);
  EXPECT_FALSE(read.depth_max_mm.has_value());
  // Images of the wrong size are refused, naming the camera.
  AllInFocusConverter converter(s.Geometry(), 0, 1, AllInFocusOptions());
  std::vector<cv::Mat> wrong = s.cameras;
  wrong[2] = cv::Mat(10, 10, CV_8UC3);
  EXPECT_THAT(ErrorOf([&] { converter.Prepare(wrong); }), HasSubstr(s.rig.cameras[2].name));
}

}  // namespace
}  // namespace lfd
