#include "lfd/scene/renderers.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "lfd/display/display_geometry.h"
#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

constexpr int kTile = 32;

uint8_t ToByte(float c) { return static_cast<uint8_t>(std::clamp(c, 0.0f, 1.0f) * 255.0f + 0.5f); }

}  // namespace

void TraceRetargeted(const RayTracer& tracer, const RetargetedTracing& rt, const Ray* display_rays, int n,
                     Hit* hits) {
  // Rounds: each traces the next piece of every ray still unresolved, in packets; pieces are
  // made only as far as a ray gets.
  std::vector<DepthRetarget::Preimage> walks;
  walks.reserve(static_cast<size_t>(n));
  std::vector<int> open, still;
  std::vector<Ray> rays(static_cast<size_t>(n));
  std::vector<double> t_max(static_cast<size_t>(n));
  std::vector<Hit> round(static_cast<size_t>(n));
  DepthRetarget::Segment seg;
  for (int i = 0; i < n; ++i) {
    walks.emplace_back(*rt.retarget, display_rays[i], rt.tolerance_mm);
    hits[i] = Hit{};
    if (walks.back().Next(&seg)) {
      rays[open.size()] = seg.ray;
      t_max[open.size()] = seg.t_max;
      open.push_back(i);
    }
  }
  while (!open.empty()) {
    tracer.Trace(rays.data(), t_max.data(), static_cast<int>(open.size()), round.data());
    still.clear();
    for (size_t k = 0; k < open.size(); ++k) {
      const int i = open[k];
      Hit& h = round[k];
      if (h.hit()) {
        h.point = rt.retarget->DisplayFromPlaced(h.point);
        hits[i] = h;
      } else if (walks[static_cast<size_t>(i)].Next(&seg)) {
        rays[still.size()] = seg.ray;  // k ≥ still.size(): this slot is already consumed
        t_max[still.size()] = seg.t_max;
        still.push_back(i);
      } else {
        hits[i] = h;  // a miss: the background
      }
    }
    open.swap(still);
  }
}

RenderedImage RenderPixels(const RayTracer& tracer, int width, int height, const RowRays& row_rays,
                           const std::function<float(const Hit&)>& depth_of, const RetargetedTracing& retargeting,
                           const PixelSampling& sampling) {
  LFD_REQUIRE(sampling.per_axis >= 1 && sampling.per_axis <= PixelSampling::kMaxPerAxis,
              "pixel sampling: {} samples a side, expected 1 … {}", sampling.per_axis, PixelSampling::kMaxPerAxis);
  RenderedImage out;
  out.colour = cv::Mat(height, width, CV_8UC3, cv::Scalar(0, 0, 0));
  out.depth = cv::Mat(height, width, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  const int s = sampling.per_axis;
  auto trace = [&](const Ray* rays, int n, Hit* hits) {
    if (retargeting.retarget) {
      TraceRetargeted(tracer, retargeting, rays, n, hits);
    } else {
      tracer.Trace(rays, n, hits);
    }
  };
  // Tiles are fixed by the image size, so the result does not depend on the thread count.
  ParallelFor2D(width, height, kTile, [&](const Tile& tile, int) {
    Ray rays[kTile];
    int columns[kTile];
    Hit hits[kTile];
    Eigen::Vector3f sum[kTile], centre[kTile];
    int count[kTile];
    bool has_ray[kTile];
    for (int y = tile.y0; y < tile.y1; ++y) {
      // The centre ray decides whether the pixel has light and gives its depth (the same
      // depth as an unsampled render, so depth truth does not depend on the sampling).
      const int n = row_rays(y, tile.x0, tile.x1, Eigen::Vector2d(0.5, 0.5), rays, columns);
      trace(rays, n, hits);
      auto* colour = out.colour.ptr<cv::Vec3b>(y);
      auto* depth = out.depth.ptr<float>(y);
      for (int i = 0; i < kTile; ++i) {
        sum[i].setZero();
        count[i] = 0;
        has_ray[i] = false;
      }
      for (int i = 0; i < n; ++i) {
        const Hit& h = hits[i];
        const int k = columns[i] - tile.x0;
        has_ray[k] = true;
        sum[k] = centre[k] = h.colour;
        count[k] = 1;
        depth[columns[i]] = h.hit() ? depth_of(h) : std::numeric_limits<float>::infinity();
      }
      // Box-filtered colour over s×s stratified points (the centre one included when s is
      // odd); points whose light misses the screen are left out of the mean, and a pixel
      // whose points all miss keeps its centre's colour.
      if (s > 1) {
        const bool centre_is_a_point = s % 2 == 1;
        if (!centre_is_a_point) {
          for (int k = 0; k < kTile; ++k) count[k] = 0, sum[k].setZero();
        }
        for (int sy = 0; sy < s; ++sy) {
          for (int sx = 0; sx < s; ++sx) {
            if (centre_is_a_point && sx == s / 2 && sy == s / 2) continue;  // traced above
            const Eigen::Vector2d within((sx + 0.5) / s, (sy + 0.5) / s);
            const int m = row_rays(y, tile.x0, tile.x1, within, rays, columns);
            trace(rays, m, hits);
            for (int i = 0; i < m; ++i) {
              const int k = columns[i] - tile.x0;
              if (!has_ray[k]) continue;
              sum[k] += hits[i].colour;
              ++count[k];
            }
          }
        }
      }
      for (int k = 0; k < tile.x1 - tile.x0; ++k) {
        if (!has_ray[k]) continue;
        const Eigen::Vector3f c = count[k] > 0 ? Eigen::Vector3f(sum[k] / static_cast<float>(count[k])) : centre[k];
        colour[tile.x0 + k] = cv::Vec3b(ToByte(c.z()), ToByte(c.y()), ToByte(c.x()));
      }
    }
  });
  return out;
}

// Row rays from a per-pixel ray function (cameras and eyes: every pixel has a ray).
template <typename F>
RowRays EveryPixel(F ray_of_pixel) {
  return [ray_of_pixel](int v, int u_begin, int u_end, const Eigen::Vector2d& within, Ray* rays, int* columns) {
    for (int u = u_begin; u < u_end; ++u) {
      rays[u - u_begin] = ray_of_pixel(Eigen::Vector2d(u + within.x(), v + within.y()));
      columns[u - u_begin] = u;
    }
    return u_end - u_begin;
  };
}

RenderedImage RenderModule(const RayTracer& tracer, const Display& display, int module,
                           const RetargetedTracing& retargeting, const PixelSampling& sampling) {
  const ModuleProjection& m = display.module(module);
  return RenderPixels(
      tracer, m.width(), m.height(),
      [&](int v, int u_begin, int u_end, const Eigen::Vector2d& within, Ray* rays, int* columns) {
        return RenderingRaysOfRow(display, module, v, u_begin, u_end, rays, columns, within);
      },
      [](const Hit& h) { return static_cast<float>(h.point.z()); }, retargeting, sampling);
}

RenderedImage RenderModuleColumns(const RayTracer& tracer, const Display& display, int module, int u_begin, int u_end,
                                  const RetargetedTracing& retargeting, const PixelSampling& sampling) {
  const ModuleProjection& m = display.module(module);
  LFD_REQUIRE(0 <= u_begin && u_begin <= u_end && u_end <= m.width(), "module {}: columns [{}, {}) are not within its {} columns",
              module, u_begin, u_end, m.width());
  return RenderPixels(
      tracer, m.width(), m.height(),
      [&](int v, int b, int e, const Eigen::Vector2d& within, Ray* rays, int* columns) {
        b = std::max(b, u_begin);
        e = std::min(e, u_end);
        return b < e ? RenderingRaysOfRow(display, module, v, b, e, rays, columns, within) : 0;
      },
      [](const Hit& h) { return static_cast<float>(h.point.z()); }, retargeting, sampling);
}

RenderedImage RenderCamera(const RayTracer& tracer, const Camera& camera, const PixelSampling& sampling) {
  const Rigid3d& camera_from_world = camera.camera_from_world;
  return RenderPixels(
      tracer, camera.width, camera.height,
      EveryPixel([&](const Eigen::Vector2d& pixel) { return camera.RayOfPixel(pixel); }),
      [&](const Hit& h) { return static_cast<float>((camera_from_world * h.point).z()); }, {}, sampling);
}

RenderedImage RenderView(const RayTracer& tracer, const Display& display, const Eigen::Vector3d& eye,
                         int width, int height, const RetargetedTracing& retargeting,
                         const PixelSampling& sampling) {
  CheckEyePosition(eye);
  LFD_REQUIRE(width > 0 && height > 0, "view size must be positive, got {}×{}", width, height);
  const double w = display.screen_width_mm(), h = display.screen_height_mm();
  return RenderPixels(
      tracer, width, height,
      EveryPixel([&](const Eigen::Vector2d& pixel) {
        const Eigen::Vector3d s(-0.5 * w + pixel.x() * w / width, 0.5 * h - pixel.y() * h / height, 0.0);
        return Ray{eye, (s - eye).normalized()};
      }),
      [](const Hit& hit) { return static_cast<float>(hit.point.z()); }, retargeting, sampling);
}

}  // namespace lfd
