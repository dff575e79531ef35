#pragma once
// Ground-truth renders (issue 3): a rig camera's view, a display module's image along its
// rendering rays (the synthetic light field path, thesis 2.6), and a pinhole view from any eye
// through the screen rectangle (an off-axis frustum: what an ideal window would show).

#include <functional>
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lfd/capture/camera.h"
#include "lfd/display/depth_retarget.h"
#include "lfd/display/display.h"
#include "lfd/scene/ray_tracer.h"

namespace lfd {

struct RenderedImage {
  cv::Mat colour;  // CV_8UC3, BGR (OpenCV order)
  // CV_32F; see each function for what it holds. +inf: the ray hit nothing (background);
  // NaN: the pixel has no ray (module light that misses the screen).
  cv::Mat depth;
};

// Depth retargeting for display renders: the tracer is baked in the placed frame and every
// display ray is followed along its preimage (DepthRetarget::PlacedSegments); hits are
// reported in the display frame. Null: the tracer is baked in the display frame itself.
struct RetargetedTracing {
  const DepthRetarget* retarget = nullptr;
  double tolerance_mm = 0.1;  // chord distance from the curved preimage, a twentieth of a lfd72 pixel
};

// How many rays a pixel's colour averages. A camera pixel integrates the light over its area
// and a projector pixel emits over its own; one ray through the centre point-samples instead,
// and texture finer than a pixel aliases into noise that no neighbouring pixel predicts (on
// `default` from linear18 that noise alone kept every conversion below 28 dB against the
// truth: docs/all-in-focus.md "Pixels are areas"). s×s stratified points, a box
// filter over the pixel, model the integration. Depth stays the centre ray's, so depth truth
// and usage do not depend on the sampling.
struct PixelSampling {
  static constexpr int kMaxPerAxis = 8;
  // What the ground truth uses (the `lfd scene` renders, the demo, the viewer, the studies):
  // 3×3 is within 0.2 dB of 4×4 on default's conversions, at 9/16 of the rays.
  static constexpr int kGroundTruthPerAxis = 3;
  static PixelSampling GroundTruth() { return PixelSampling{kGroundTruthPerAxis}; }

  int per_axis = 1;  // s; 1: one ray through the pixel centre (a rasteriser without multisampling)
};

// Module `module`'s image traced along its rendering rays; depth = display-space z (mm) of
// the hit. `tracer` must be baked in the display frame (the placed frame when retargeting).
RenderedImage RenderModule(const RayTracer& tracer, const Display& display, int module,
                           const RetargetedTracing& retargeting = {}, const PixelSampling& sampling = {});

// Only the framebuffer columns [u_begin, u_end) of module `module` (the rest black, depth NaN):
// what one eye sees of it (Emulator::ModuleColumnsSeen).
RenderedImage RenderModuleColumns(const RayTracer& tracer, const Display& display, int module, int u_begin, int u_end,
                                  const RetargetedTracing& retargeting = {}, const PixelSampling& sampling = {});

// A rig camera's image; depth = camera-frame z of the hit, in the rig's world unit. `tracer`
// must be baked in the world frame.
RenderedImage RenderCamera(const RayTracer& tracer, const Camera& camera, const PixelSampling& sampling = {});

// What an eye at `eye` (display mm, z > 0) sees through the screen rectangle, width × height
// pixels over the screen (pixel (i, j) looks through screen point
// (−W/2 + (i + ½)·W/width, H/2 − (j + ½)·H/height, 0)); depth = display z (mm). Throws
// InputError for an eye that CheckEyePosition (display_geometry.h) refuses.
RenderedImage RenderView(const RayTracer& tracer, const Display& display, const Eigen::Vector3d& eye,
                         int width, int height, const RetargetedTracing& retargeting = {},
                         const PixelSampling& sampling = {});

// Writes the rays through (u + within.x, v + within.y), u in [u_begin, u_end), of row v to
// rays[], their u to columns[], and returns how many (pixels without a ray are left out).
using RowRays =
    std::function<int(int v, int u_begin, int u_end, const Eigen::Vector2d& within, Ray* rays, int* columns)>;

// The shared loop: traces every row's rays (tiles over all cores, packets of 8 along rows)
// and stores depth_of(hit).
RenderedImage RenderPixels(const RayTracer& tracer, int width, int height, const RowRays& row_rays,
                           const std::function<float(const Hit&)>& depth_of,
                           const RetargetedTracing& retargeting = {}, const PixelSampling& sampling = {});

// Traces display rays through a retargeting (see RetargetedTracing): hit points in the display
// frame, colours from the placed scene.
void TraceRetargeted(const RayTracer& placed_tracer, const RetargetedTracing& retargeting, const Ray* display_rays,
                     int n, Hit* hits);

}  // namespace lfd
