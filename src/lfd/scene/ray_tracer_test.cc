#include "lfd/scene/ray_tracer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "lfd/capture/rig.h"
#include "lfd/display/display_geometry.h"
#include "lfd/display/display_json.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/error.h"
#include "lfd/util/parallel.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

TEST(RayTracer, LayersDepthEqualsAnalyticPlaneDepth) {
  const Display display = LoadDisplayPreset("lfd72");
  const Scene scene = MakeBuiltinScene("layers");
  const Sim3d display_from_world = DisplayFromWorld(scene, display);
  const RayTracer tracer(scene, display_from_world);
  const std::vector<double> planes = LayersPlaneDepths();
  int hits_per_plane[4] = {0, 0, 0, 0};
  for (int module : {0, 23, 36, 71}) {
    const ModuleProjection& m = display.module(module);
    for (int v = 0; v < m.height(); v += 3) {
      for (int u = 0; u < m.width(); u += 3) {
        const auto ray = RenderingRayOfPixel(display, module, Eigen::Vector2d(u + 0.5, v + 0.5));
        if (!ray) continue;
        const Hit hit = tracer.Trace(*ray);
        ASSERT_TRUE(hit.hit()) << "module " << module << " pixel " << u << "," << v;
        const int plane = hit.object_id - 1;
        ASSERT_GE(plane, 0);
        ASSERT_LT(plane, 4);
        const double expected = (display_from_world * Eigen::Vector3d(0, 0, planes[plane])).z();
        ASSERT_NEAR(hit.point.z(), expected, 1e-4) << "module " << module << " pixel " << u << "," << v;
        ++hits_per_plane[plane];
      }
    }
  }
  for (int p = 0; p < 4; ++p) EXPECT_GT(hits_per_plane[p], 100) << "plane " << p << " must be seen";
  // The plane at world z = 0 is exactly on the screen.
  EXPECT_NEAR((display_from_world * Eigen::Vector3d(0, 0, 0)).z(), 0.0, 1e-12);
}

TEST(RayTracer, ScreenPlanePointLooksTheSameFromEveryModule) {
  const Display display = LoadDisplayPreset("lfd72");
  const Scene scene = MakeBuiltinScene("layers");
  const RayTracer tracer(scene, DisplayFromWorld(scene, display));
  const double w = display.screen_width_mm();
  for (const Eigen::Vector3d& s : {Eigen::Vector3d(10.0, 20.0, 0.0), Eigen::Vector3d(-150.0, -200.0, 0.0),
                                  Eigen::Vector3d(170.0, 180.0, 0.0)}) {
    int modules_seen = 0;
    Eigen::Vector3f colour = Eigen::Vector3f::Zero();
    for (int module = 0; module < display.num_modules(); ++module) {
      for (int fold = -1; fold <= 1; ++fold) {
        const auto pixel = display.module(module).Project(Eigen::Vector3d(UnfoldX(s.x(), fold, w), s.y(), 0));
        if (!pixel || !display.module(module).InViewport(*pixel)) continue;
        const auto ray = RenderingRayOfPixel(display, module, *pixel);
        ASSERT_TRUE(ray.has_value());
        const Hit hit = tracer.Trace(*ray);
        ASSERT_EQ(hit.object_id, 2) << "the screen-plane layer";
        EXPECT_LT((hit.point - s).norm(), 1e-3) << "module " << module;
        if (modules_seen++ == 0) colour = hit.colour;
        EXPECT_LT((hit.colour - colour).norm(), 1e-3) << "module " << module;  // < ¼ of an 8-bit level
      }
    }
    EXPECT_GT(modules_seen, 40);
  }
}

TEST(RayTracer, CameraViewOfQuadMatchesAnalyticProjection) {
  const Scene scene = MakeBuiltinScene("screen");
  const RayTracer tracer(scene, Sim3d());
  Camera cam;
  cam.width = 320;
  cam.height = 200;
  cam.K = IntrinsicsFromFov(cam.width, cam.height, 60.0);
  cam.K(0, 2) += 3.3;  // an off-centre principal point
  cam.camera_from_world = LookAt(Eigen::Vector3d(0.6, 0.25, 1.5), Eigen::Vector3d(0.1, 0, 0));
  const RenderedImage image = RenderCamera(tracer, cam);
  // The quad's corners (world), projected.
  const Eigen::Vector3d corners[4] = {{-0.8, 0.45, 0}, {0.8, 0.45, 0}, {0.8, -0.45, 0}, {-0.8, -0.45, 0}};
  Eigen::Vector2d p[4];
  for (int i = 0; i < 4; ++i) p[i] = *cam.Project(corners[i]);
  auto edge_distance = [&](const Eigen::Vector2d& q) {
    double best = 1e9;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d a = p[i], b = p[(i + 1) % 4];
      const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (a + t * (b - a) - q).norm());
    }
    return best;
  };
  auto inside = [&](const Eigen::Vector2d& q) {
    int sign = 0;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d a = p[i], b = p[(i + 1) % 4];
      const double cross = (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x();
      const int s = cross > 0 ? 1 : -1;
      if (sign != 0 && s != sign) return false;
      sign = s;
    }
    return true;
  };
  int covered = 0, mismatches_far_from_edges = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector2d centre(u + 0.5, v + 0.5);
      const bool rendered = std::isfinite(image.depth.at<float>(v, u));
      covered += rendered;
      if (rendered != inside(centre) && edge_distance(centre) > 0.5) ++mismatches_far_from_edges;
    }
  }
  EXPECT_GT(covered, 5000);
  EXPECT_EQ(mismatches_far_from_edges, 0);
}

TEST(RayTracer, RenderIsBitIdenticalAcrossRunsAndThreadCounts) {
  const Display display = LoadDisplayPreset("lfd72");
  const Scene scene = MakeBuiltinScene("default");
  auto render = [&](int threads) {
    SetNumThreads(threads);
    const RayTracer tracer(scene, DisplayFromWorld(scene, display));
    return RenderModule(tracer, display, 40);
  };
  const RenderedImage a = render(1), b = render(2), c = render(2);
  SetNumThreads(0);
  for (const RenderedImage* other : {&b, &c}) {
    ASSERT_EQ(std::memcmp(a.colour.data, other->colour.data, a.colour.total() * a.colour.elemSize()), 0);
    ASSERT_EQ(std::memcmp(a.depth.data, other->depth.data, a.depth.total() * a.depth.elemSize()), 0);
  }
  // The image is not trivial: it shows several colours and depths.
  double lo, hi;
  cv::minMaxLoc(a.depth, &lo, &hi, nullptr, nullptr, cv::Mat(a.depth == a.depth));
  EXPECT_LT(lo, hi);
}

// s×s pixel sampling is the box filter of a point-sampled render at s× the resolution: the
// sample points of pixel (u, v) are the centres of pixels (s·u + i, s·v + j) there. Depth
// stays the centre ray's, and the result does not depend on the thread count.
TEST(RayTracer, PixelSamplingIsTheBoxFilterOfAFinerRender) {
  const Scene scene = MakeBuiltinScene("default");  // its ground texture is finer than these pixels
  const RayTracer tracer(scene, Sim3d());
  Camera cam;
  cam.width = 160;
  cam.height = 120;
  cam.K = IntrinsicsFromFov(cam.width, cam.height, 55.0);
  cam.camera_from_world = LookAt(scene.viewpoint, scene.roi.centre);
  Camera fine = cam;
  fine.width *= 3;
  fine.height *= 3;
  fine.K.topRows(2) *= 3.0;
  const RenderedImage point = RenderCamera(tracer, cam);
  const RenderedImage sampled = RenderCamera(tracer, cam, PixelSampling{3});
  cv::Mat box;
  cv::resize(RenderCamera(tracer, fine).colour, box, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_AREA);
  cv::Mat difference;
  cv::absdiff(sampled.colour, box, difference);
  double worst = 0;
  cv::minMaxLoc(difference.reshape(1), nullptr, &worst);
  EXPECT_LE(worst, 1.0) << "a sampled pixel differs from the mean of its 3×3 fine pixels (8-bit rounding)";
  cv::absdiff(sampled.colour, point.colour, difference);
  EXPECT_GT(cv::mean(difference)[0], 1.0) << "point and box-filtered samples of a fine texture should differ";
  ASSERT_EQ(std::memcmp(point.depth.data, sampled.depth.data, point.depth.total() * point.depth.elemSize()), 0);

  SetNumThreads(1);
  const RenderedImage one_thread = RenderCamera(tracer, cam, PixelSampling{3});
  SetNumThreads(0);
  EXPECT_EQ(std::memcmp(one_thread.colour.data, sampled.colour.data, sampled.colour.total() * 3), 0);

  for (int bad : {0, -1, PixelSampling::kMaxPerAxis + 1}) {
    EXPECT_THROW(RenderCamera(tracer, cam, PixelSampling{bad}), InputError) << bad;
  }
}

TEST(RayTracer, MissesReturnBackgroundAndInfiniteDepth) {
  const Scene scene = MakeBuiltinScene("screen");
  const RayTracer tracer(scene, Sim3d());
  const Hit miss = tracer.Trace(Ray{Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 1)});
  EXPECT_FALSE(miss.hit());
  EXPECT_TRUE(std::isinf(miss.distance));
  EXPECT_EQ(miss.colour, scene.background);
  const Hit hit = tracer.Trace(Ray{Eigen::Vector3d(0.1, 0.1, 1), Eigen::Vector3d(0, 0, -1)});
  EXPECT_TRUE(hit.hit());
  EXPECT_NEAR(hit.distance, 1.0, 1e-9);
}

// Issue 26 item 5: a ray Embree cannot trace (an origin beyond its ±1.8e18, NaN, an infinite
// direction) tripped Embree's own assertion and aborted the process (exit 134). Each is now an
// InputError naming the ray, before the packet holding it reaches Embree, as are rays the
// tracer's contract refuses (zero or non-unit directions, a NaN or negative t_max).
TEST(RayTracer, RaysEmbreeCannotTraceAreInputErrorsNamingTheRay) {
  const Scene scene = MakeBuiltinScene("screen");
  const RayTracer tracer(scene, Sim3d());
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d above(0.1, 0.1, 1.0), down(0, 0, -1);
  struct Case {
    Ray ray;
    double t_max;
    const char* what;
  };
  const std::vector<Case> cases = {
      {{Eigen::Vector3d(1e20, 0, 2500), down}, inf, "origin 1e20 (the issue's eye)"},
      {{Eigen::Vector3d(0, 1e308, 1), down}, inf, "origin 1e308"},
      {{Eigen::Vector3d(nan, 0, 1), down}, inf, "NaN origin"},
      {{Eigen::Vector3d(0, 0, inf), down}, inf, "infinite origin"},
      {{Eigen::Vector3d(0, 0, 1.000001 * RayTracer::kMaxOriginCoordinate), down}, inf, "just beyond the bound"},
      {{above, Eigen::Vector3d::Zero()}, inf, "zero direction"},
      {{above, Eigen::Vector3d(0, nan, -1)}, inf, "NaN direction"},
      {{above, Eigen::Vector3d(0, 0, -1e100)}, inf, "a direction infinite as a float"},
      {{above, Eigen::Vector3d(0, 0, -2)}, inf, "a direction of length 2"},
      {{above, down}, nan, "NaN t_max"},
      {{above, down}, -1.0, "negative t_max"},
  };
  for (const Case& c : cases) {
    // The bad ray in the middle of the second packet, between good ones.
    std::vector<Ray> rays(20, Ray{above, down});
    std::vector<double> t_max(20, 10.0);
    std::vector<Hit> hits(20);
    rays[13] = c.ray;
    t_max[13] = c.t_max;
    const std::string message =
        testing::InputErrorMessage([&] { tracer.Trace(rays.data(), t_max.data(), 20, hits.data()); });
    EXPECT_THAT(message, HasSubstr("ray tracer (scene \"screen\"): ray 13 of 20 has origin")) << c.what;
    EXPECT_THAT(message, HasSubstr("within ±1e+09")) << c.what;
    if (std::isinf(c.t_max)) {
      EXPECT_THROW(tracer.Trace(c.ray), InputError) << c.what;
    }
  }
  // The bounds themselves are traced: an origin at ±kMaxOriginCoordinate, +inf t_max, a
  // direction normalised in double precision.
  const Hit far = tracer.Trace(Ray{Eigen::Vector3d(0.1, 0.1, RayTracer::kMaxOriginCoordinate), down});
  EXPECT_TRUE(far.hit());
  EXPECT_NEAR(far.distance, RayTracer::kMaxOriginCoordinate, 1e-3);
  const Hit slanted = tracer.Trace(Ray{above, Eigen::Vector3d(0.1, 0.2, -1).normalized()});
  EXPECT_TRUE(slanted.hit());
}

// A bad ray traced in a ParallelFor worker thread reaches the caller as the same InputError
// (TBB carries the exception out of parallel_for and the arena), not as std::terminate.
TEST(RayTracer, ABadRayInAWorkerThreadReachesTheCallerAsTheSameInputError) {
  const Scene scene = MakeBuiltinScene("screen");
  const RayTracer tracer(scene, Sim3d());
  SetNumThreads(2);
  const std::thread::id caller = std::this_thread::get_id();
  std::mutex mutex;
  std::condition_variable worker_started;
  bool worker_seen = false, gave_up = false;
  // Tiles on the caller's thread wait (with one deadline) until a worker has made its rays, so
  // that a worker, not the caller, meets the bad ray.
  const RowRays row_rays = [&](int v, int u_begin, int u_end, const Eigen::Vector2d&, Ray* rays, int* columns) {
    const bool on_worker = std::this_thread::get_id() != caller;
    {
      std::unique_lock<std::mutex> lock(mutex);
      if (on_worker) {
        worker_seen = true;
        worker_started.notify_all();
      } else if (!gave_up) {
        gave_up = !worker_started.wait_for(lock, std::chrono::seconds(30), [&] { return worker_seen; });
      }
    }
    for (int u = u_begin; u < u_end; ++u) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      rays[u - u_begin] = Ray{Eigen::Vector3d(on_worker ? nan : 0.01 * u, 0.01 * v, 1.0), Eigen::Vector3d(0, 0, -1)};
      columns[u - u_begin] = u;
    }
    return u_end - u_begin;
  };
  std::string message;
  bool other_exception = false;
  try {
    RenderPixels(tracer, 256, 256, row_rays, [](const Hit& h) { return static_cast<float>(h.distance); });
  } catch (const InputError& e) {
    message = e.what();
  } catch (...) {
    other_exception = true;
  }
  SetNumThreads(0);
  EXPECT_FALSE(other_exception) << "the tracer's InputError changed type on its way out of the worker";
  if (!worker_seen) GTEST_SKIP() << "no worker thread ran a tile (one hardware thread?)";
  EXPECT_THAT(message, HasSubstr("ray tracer (scene \"screen\"): ray 0 of 32 has origin (nan"));
}

// The eye of a view is checked before any ray is made (the eyes aborted inside Embree),
// with the rule the viewer's parameters follow (CheckEyePosition).
TEST(RayTracer, ViewsFromEyesOutOfRangeAreRefusedNamingTheEye) {
  const Display display = LoadDisplayPreset("lfd72");
  const Scene scene = MakeBuiltinScene("screen");
  const RayTracer tracer(scene, DisplayFromWorld(scene, display));
  auto view_error = [&](const Eigen::Vector3d& eye) {
    return testing::InputErrorMessage([&] { RenderView(tracer, display, eye, 64, 36); });
  };
  EXPECT_THAT(view_error(Eigen::Vector3d(1e20, 0, 2500)),
              HasSubstr("eye position (1e+20, 0, 2500) mm: each coordinate must be finite and within ±100000 mm"));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(1e308, 0, 0), Eigen::Vector3d(0, 1e308, 2500),
                                     Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, 0, 1e300),
                                     Eigen::Vector3d(0, 0, inf), Eigen::Vector3d(0, 0, 100000.001)}) {
    EXPECT_THAT(view_error(eye), HasSubstr("must be finite and within ±100000 mm")) << eye.transpose();
  }
  EXPECT_THAT(view_error(Eigen::Vector3d(0, 0, -10)), HasSubstr("eye position (0, 0, -10) mm: expected a point in front of the screen"));
  EXPECT_THAT(view_error(Eigen::Vector3d(0, 0, 0)), HasSubstr("in front of the screen"));
  // The range's corners are views like any other.
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(kMaxEyeCoordinateMm, -kMaxEyeCoordinateMm, kMaxEyeCoordinateMm),
                                     Eigen::Vector3d(0, 0, 1e-3)}) {
    const RenderedImage view = RenderView(tracer, display, eye, 64, 36);
    EXPECT_EQ(view.colour.size(), cv::Size(64, 36));
    EXPECT_GT(cv::countNonZero(view.depth == view.depth), 0) << "every pixel looks through the screen: it has a ray";
  }
}

// courtyard's content is what defeats depth estimation: its highlights move with the viewer,
// its floor repeats exactly, its backdrop lies far behind the screen once placed.
TEST(BuiltinScenes, CourtyardHasMovingHighlightsPeriodicTextureAndADeepBackdrop) {
  const Display display = LoadDisplayPreset("lfd72");
  const Scene scene = MakeBuiltinScene("courtyard");
  const Sim3d display_from_world = DisplayFromWorld(scene, display);
  const RayTracer tracer(scene, display_from_world);
  // The shiny sphere's brightest pixel moves between two eyes 500 mm apart more than its
  // centre does (a highlight is view-dependent; the matte texture is not).
  auto brightest = [&](double eye_x) {
    const RenderedImage v = RenderView(tracer, display, Eigen::Vector3d(eye_x, 0, 2500), 533, 300);
    cv::Mat gray;
    cv::cvtColor(v.colour, gray, cv::COLOR_BGR2GRAY);
    cv::Point at;
    cv::minMaxLoc(gray, nullptr, nullptr, nullptr, &at);
    return at;
  };
  const cv::Point a = brightest(-250), b = brightest(250);
  EXPECT_GT(std::abs(a.x - b.x), 3) << "highlight at " << a << " and " << b;
  // The floor's texture repeats exactly: shifting it by one checker period changes nothing.
  const Texture& floor = scene.textures[0];
  const int period = floor.width / 4;  // 8 squares: a period is two
  for (int y = 0; y < floor.height; y += 7)
    for (int x = 0; x + period < floor.width; x += 5)
      ASSERT_EQ(floor.rgb[3 * (y * floor.width + x)], floor.rgb[3 * (y * floor.width + x + period)]);
  // The backdrop is metres behind the screen, far beyond the comfortable range.
  double backdrop_z = 0;
  for (const Mesh& m : scene.meshes) {
    if (m.name == "backdrop") backdrop_z = (display_from_world * m.positions[0].cast<double>()).z();
  }
  EXPECT_LT(backdrop_z, -4 * display.comfortable_back_mm());
}

TEST(BuiltinScenes, DefaultAndTowersHaveTheirDepths) {
  const Scene d = MakeBuiltinScene("default");
  EXPECT_NEAR(d.roi.extents.z(), 10.5, 1.0);  // "about 10 m deep" (Sungliders: 10.2 m)
  const Scene t = MakeBuiltinScene("towers");
  EXPECT_NEAR(t.roi.extents.z(), 7.7, 1e-9);  // Zenith: 7.7 m
  // Objects from about 1.5 m to 12 m in front of the default viewpoint.
  double nearest = 1e9, farthest = 0;
  for (const Mesh& m : d.meshes) {
    if (m.object_id == 0) continue;  // the ground
    for (const auto& p : m.positions) {
      const double dz = d.viewpoint.z() - p.z();
      nearest = std::min(nearest, dz);
      farthest = std::max(farthest, dz);
    }
  }
  EXPECT_NEAR(nearest, 1.5, 0.5);
  EXPECT_NEAR(farthest, 12.0, 1.5);
  EXPECT_GT(d.TriangleCount(), 30000u);  // the benchmark scene: about 40k triangles
  EXPECT_THROW(MakeBuiltinScene("nope"), InputError);
}

}  // namespace
}  // namespace lfd

namespace lfd {
namespace {

TEST(Placement, RegionOfInterestFitsTheDisplayVolume) {
  const Display display = LoadDisplayPreset("lfd72");
  for (const std::string name : {"default", "towers", "layers", "screen"}) {
    Scene scene = MakeBuiltinScene(name);
    scene.placement_pitch_deg = 0.0;
    const Sim3d t = DisplayFromWorld(scene, display);
    const Eigen::Vector3d size = t.scale * scene.roi.extents;
    EXPECT_LE(size.x(), display.screen_width_mm() + 1e-9) << name;
    EXPECT_LE(size.y(), display.screen_height_mm() + 1e-9) << name;
    EXPECT_LE(size.z(), display.depth_budget_mm() + 1e-9) << name;
    // The binding axis fills the display exactly.
    const double fill = std::max({size.x() / display.screen_width_mm(), size.y() / display.screen_height_mm(),
                                  size.z() / display.depth_budget_mm()});
    EXPECT_NEAR(fill, 1.0, 1e-12) << name;
    const Eigen::Vector3d centre = t * scene.roi.centre;
    EXPECT_NEAR(centre.z(), -scene.behind_screen_fraction * display.comfortable_back_mm(), 1e-9) << name;
    EXPECT_NEAR(centre.x(), 0.0, 1e-9) << name;
  }
  // An explicit transform overrides the placement.
  Scene scene = MakeBuiltinScene("screen");
  scene.display_from_world = Sim3d(123.0, Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(DisplayFromWorld(scene, display).scale, 123.0);
}

}  // namespace
}  // namespace lfd
