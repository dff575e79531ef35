#pragma once
// Ground-truth renders (issue 3): a rig camera's view, a display module's image along its
// rendering rays (the synthetic light field path, thesis 2.6), and a pinhole view from any eye
// through the screen rectangle (an off-axis frustum: what an ideal window would show).

#include <functional>
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lfd/capture/camera.h"
#include "lfd/display/display.h"
#include "lfd/scene/ray_tracer.h"

namespace lfd {

struct RenderedImage {
  cv::Mat colour;  // CV_8UC3, BGR (OpenCV order)
  // CV_32F; see each function for what it holds. +inf: the ray hit nothing (background);
  // NaN: the pixel has no ray (module light that misses the screen).
  cv::Mat depth;
};

// Module `module`'s image traced along its rendering rays; depth = display-space z (mm) of
// the hit. `tracer` must be baked in the display frame.
RenderedImage RenderModule(const RayTracer& tracer, const Display& display, int module);

// A rig camera's image; depth = camera-frame z of the hit, in the rig's world unit. `tracer`
// must be baked in the world frame.
RenderedImage RenderCamera(const RayTracer& tracer, const Camera& camera);

// What an eye at `eye` (display mm, z > 0) sees through the screen rectangle, width × height
// pixels over the screen (pixel (i, j) looks through screen point
// (−W/2 + (i + ½)·W/width, H/2 − (j + ½)·H/height, 0)); depth = display z (mm).
RenderedImage RenderView(const RayTracer& tracer, const Display& display, const Eigen::Vector3d& eye,
                         int width, int height);

// The shared loop: traces ray_of_pixel(u + ½, v + ½) for every pixel (tiles over all cores,
// packets of 8 along rows) and stores depth_of(hit, ray).
RenderedImage RenderPixels(const RayTracer& tracer, int width, int height,
                           const std::function<std::optional<Ray>(const Eigen::Vector2d&)>& ray_of_pixel,
                           const std::function<float(const Hit&, const Ray&)>& depth_of);

}  // namespace lfd
