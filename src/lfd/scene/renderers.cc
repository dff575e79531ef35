#include "lfd/scene/renderers.h"

#include <cmath>
#include <limits>
#include <vector>

#include "lfd/display/display_geometry.h"
#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

constexpr int kTile = 32;

uint8_t ToByte(float c) { return static_cast<uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); }

}  // namespace

RenderedImage RenderPixels(const RayTracer& tracer, int width, int height,
                           const std::function<std::optional<Ray>(const Eigen::Vector2d&)>& ray_of_pixel,
                           const std::function<float(const Hit&, const Ray&)>& depth_of) {
  RenderedImage out;
  out.colour = cv::Mat(height, width, CV_8UC3, cv::Scalar(0, 0, 0));
  out.depth = cv::Mat(height, width, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  // Tiles are fixed by the image size, so the result does not depend on the thread count.
  ParallelFor2D(width, height, kTile, [&](const Tile& tile, int) {
    std::vector<Ray> rays;
    std::vector<int> columns;
    std::vector<Hit> hits;
    for (int y = tile.y0; y < tile.y1; ++y) {
      rays.clear();
      columns.clear();
      for (int x = tile.x0; x < tile.x1; ++x) {
        const auto ray = ray_of_pixel(Eigen::Vector2d(x + 0.5, y + 0.5));
        if (!ray) continue;
        rays.push_back(*ray);
        columns.push_back(x);
      }
      hits.resize(rays.size());
      tracer.Trace(rays.data(), static_cast<int>(rays.size()), hits.data());
      auto* colour = out.colour.ptr<cv::Vec3b>(y);
      auto* depth = out.depth.ptr<float>(y);
      for (size_t i = 0; i < rays.size(); ++i) {
        const Hit& h = hits[i];
        colour[columns[i]] = cv::Vec3b(ToByte(h.colour.z()), ToByte(h.colour.y()), ToByte(h.colour.x()));
        depth[columns[i]] = h.hit() ? depth_of(h, rays[i]) : std::numeric_limits<float>::infinity();
      }
    }
  });
  return out;
}

RenderedImage RenderModule(const RayTracer& tracer, const Display& display, int module) {
  const ModuleProjection& m = display.module(module);
  return RenderPixels(
      tracer, m.width(), m.height(),
      [&](const Eigen::Vector2d& pixel) { return RenderingRayOfPixel(display, module, pixel); },
      [](const Hit& h, const Ray&) { return static_cast<float>(h.point.z()); });
}

RenderedImage RenderCamera(const RayTracer& tracer, const Camera& camera) {
  const Rigid3d& camera_from_world = camera.camera_from_world;
  return RenderPixels(
      tracer, camera.width, camera.height,
      [&](const Eigen::Vector2d& pixel) { return std::optional<Ray>(camera.RayOfPixel(pixel)); },
      [&](const Hit& h, const Ray&) { return static_cast<float>((camera_from_world * h.point).z()); });
}

RenderedImage RenderView(const RayTracer& tracer, const Display& display, const Eigen::Vector3d& eye,
                         int width, int height) {
  LFD_REQUIRE(eye.allFinite() && eye.z() > 0.0,
              "eye ({}, {}, {}): expected a point in front of the screen (z > 0, display mm)",
              eye.x(), eye.y(), eye.z());
  LFD_REQUIRE(width > 0 && height > 0, "view size must be positive, got {}×{}", width, height);
  const double w = display.screen_width_mm(), h = display.screen_height_mm();
  return RenderPixels(
      tracer, width, height,
      [&](const Eigen::Vector2d& pixel) {
        const Eigen::Vector3d s(-0.5 * w + pixel.x() * w / width, 0.5 * h - pixel.y() * h / height, 0.0);
        return std::optional<Ray>(Ray{eye, (s - eye).normalized()});
      },
      [](const Hit& hit, const Ray&) { return static_cast<float>(hit.point.z()); });
}

}  // namespace lfd
