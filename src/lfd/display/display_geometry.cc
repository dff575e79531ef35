#include "lfd/display/display_geometry.h"

#include <algorithm>
#include <cmath>

#include "lfd/util/check.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

int FoldOf(double x_unfolded, double w) { return static_cast<int>(std::lround(x_unfolded / w)); }

bool OnScreen(const Display& display, double x, double y) {
  const double hw = 0.5 * display.screen_width_mm(), hh = 0.5 * display.screen_height_mm();
  // A tiny tolerance keeps pixels whose light lands exactly on the screen border.
  constexpr double kEps = 1e-9;
  return std::abs(x) <= hw * (1 + kEps) && std::abs(y) <= hh * (1 + kEps);
}

}  // namespace

void CheckEyePosition(const Eigen::Vector3d& eye) {
  LFD_REQUIRE(eye.allFinite() && eye.cwiseAbs().maxCoeff() <= kMaxEyeCoordinateMm,
              "eye position ({}, {}, {}) mm: each coordinate must be finite and within ±{} mm", eye.x(), eye.y(),
              eye.z(), kMaxEyeCoordinateMm);
  LFD_REQUIRE(eye.z() > 0.0, "eye position ({}, {}, {}) mm: expected a point in front of the screen (z > 0)",
              eye.x(), eye.y(), eye.z());
}

double FoldX(double x_unfolded, int fold, double w) {
  return (fold % 2 == 0) ? x_unfolded - fold * w : fold * w - x_unfolded;
}

double UnfoldX(double x, int fold, double w) {
  return (fold % 2 == 0) ? x + fold * w : fold * w - x;
}

namespace {

// Where light leaving module centre e along d (any length) lands on the screen.
inline bool LandOnScreen(const Display& display, const Eigen::Vector3d& e, const Eigen::Vector3d& d,
                         ScreenHit& hit) {
  if (!(d.z() > 0.0)) return false;  // light that never reaches the screen plane
  const double t = -e.z() / d.z();
  const double x_unfolded = e.x() + t * d.x();
  const double y = e.y() + t * d.y();
  const double w = display.screen_width_mm();
  const int fold = FoldOf(x_unfolded, w);
  if (fold != 0 && (!display.mirrors() || std::abs(fold) > kMaxMirrorFolds)) return false;
  hit.fold = fold;
  hit.point = Eigen::Vector3d(FoldX(x_unfolded, fold, w), y, 0.0);
  if (!OnScreen(display, hit.point.x(), y)) return false;
  hit.emitter = Eigen::Vector3d(FoldX(e.x(), fold, w), e.y(), e.z());
  return true;
}

}  // namespace

std::optional<ScreenHit> TraceModulePixel(const Display& display, int module,
                                          const Eigen::Vector2d& pixel) {
  const ModuleProjection& m = display.module(module);
  ScreenHit hit;
  if (!LandOnScreen(display, m.centre(), m.DirectionOfPixel(pixel), hit)) return std::nullopt;
  return hit;
}

Ray RenderingRay(const Display& display, const ScreenHit& hit) {
  const Eigen::Vector3d v = display.observer();
  const Eigen::Vector3d& e = hit.emitter;
  const Eigen::Vector3d& s = hit.point;
  const double eta = display.eta();
  // Where the emitted ray crosses the observer distance (thesis eq. 2.2).
  const double x_at_observer = e.x() + (s.x() - e.x()) * (v.z() - e.z()) / (s.z() - e.z());
  Ray ray;
  ray.origin = Eigen::Vector3d((1.0 - eta) * v.x() + eta * x_at_observer, v.y(), v.z());
  ray.direction = (s - ray.origin).normalized();
  return ray;
}

std::optional<Ray> RenderingRayOfPixel(const Display& display, int module,
                                       const Eigen::Vector2d& pixel) {
  const auto hit = TraceModulePixel(display, module, pixel);
  if (!hit) return std::nullopt;
  return RenderingRay(display, *hit);
}

int RenderingRaysOfRow(const Display& display, int module, int v, int u_begin, int u_end, Ray* rays,
                       int* columns, const Eigen::Vector2d& within) {
  const ModuleProjection& m = display.module(module);
  int n = 0;
  ScreenHit hit;
  for (int u = u_begin; u < u_end; ++u) {
    Eigen::Vector2d pixel(u + within.x(), v + within.y());
    if (m.has_warp()) pixel = m.warp().Invert(pixel, m.width(), m.height());
    if (!LandOnScreen(display, m.centre(), m.DirectionOfIdealPixel(pixel.x(), pixel.y()), hit)) continue;
    rays[n] = RenderingRay(display, hit);
    columns[n] = u;
    ++n;
  }
  return n;
}

std::vector<Eigen::Vector3d> LightPath(const Display& display, int module,
                                       const Eigen::Vector2d& pixel) {
  const auto hit = TraceModulePixel(display, module, pixel);
  if (!hit) return {};
  const Eigen::Vector3d e = display.module(module).centre();
  const double w = display.screen_width_mm();
  const Eigen::Vector3d landing(UnfoldX(hit->point.x(), hit->fold, w), hit->point.y(), 0.0);
  std::vector<Eigen::Vector3d> path = {e};
  // One point where the unfolded segment crosses each mirror plane x = (j ± ½)·W.
  const int step = hit->fold > 0 ? 1 : -1;
  for (int k = 0; k != hit->fold; k += step) {
    const double boundary = (k + 0.5 * step) * w;
    const double t = (boundary - e.x()) / (landing.x() - e.x());
    Eigen::Vector3d p = e + t * (landing - e);
    p.x() = FoldX(p.x(), k, w);
    path.push_back(p);
  }
  path.push_back(hit->point);
  return path;
}

std::vector<ModuleSample> ModulesReachingEye(const Display& display,
                                             const Eigen::Vector3d& screen_point,
                                             const Eigen::Vector3d& eye, int max_count) {
  std::vector<ModuleSample> samples;
  if (!OnScreen(display, screen_point.x(), screen_point.y())) return samples;
  const double w = display.screen_width_mm();
  const int max_fold = display.mirrors() ? kMaxMirrorFolds : 0;
  const double eye_angle =
      std::atan2(eye.x() - screen_point.x(), eye.z() - screen_point.z());
  for (int module = 0; module < display.num_modules(); ++module) {
    const ModuleProjection& m = display.module(module);
    for (int fold = -max_fold; fold <= max_fold; ++fold) {
      const Eigen::Vector3d landing(UnfoldX(screen_point.x(), fold, w), screen_point.y(), 0.0);
      const auto pixel = m.Project(landing);
      if (!pixel || !m.InViewport(*pixel)) continue;
      ModuleSample s;
      s.module = module;
      s.fold = fold;
      s.pixel = *pixel;
      s.emitter = Eigen::Vector3d(FoldX(m.centre().x(), fold, w), m.centre().y(), m.centre().z());
      const double emitted_angle =
          std::atan2(screen_point.x() - s.emitter.x(), screen_point.z() - s.emitter.z());
      s.angle_rad = eye_angle - emitted_angle;
      samples.push_back(s);
    }
  }
  std::sort(samples.begin(), samples.end(), [](const ModuleSample& a, const ModuleSample& b) {
    return std::abs(a.angle_rad) < std::abs(b.angle_rad);
  });
  if (max_count >= 0 && static_cast<int>(samples.size()) > max_count) samples.resize(max_count);
  return samples;
}

}  // namespace lfd
