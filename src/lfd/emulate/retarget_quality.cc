#include "lfd/emulate/retarget_quality.h"

#include <algorithm>
#include <limits>

#include "lfd/emulate/blur_model.h"
#include "lfd/emulate/emulator.h"
#include "lfd/emulate/module_images.h"
#include "lfd/emulate/observer_eyes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/error.h"

namespace lfd {

void RetargetQualityOptions::Check() const {
  LFD_REQUIRE(eyes >= 1 && eyes <= 64, "retarget quality: eyes = {}, expected 1…64", eyes);
}

RetargetReference MakeRetargetReference(const Scene& scene, const Display& d, const RetargetQualityOptions& o) {
  o.Check();
  RetargetReference r;
  r.centre = d.observer();
  r.eyes = ObserverLineEyes(d, o.eyes);
  const RayTracer placed(scene, PlacedFromWorld(scene, d)), today(scene, DisplayFromWorld(scene, d));
  std::vector<Eigen::Vector3d> all = {r.centre};
  all.insert(all.end(), r.eyes.begin(), r.eyes.end());
  for (const Eigen::Vector3d& e : all) {
    r.placed.push_back(RenderView(placed, d, e, d.equivalent_width(), d.equivalent_height()).colour);
    r.today.push_back(RenderView(today, d, e, d.equivalent_width(), d.equivalent_height()).colour);
  }
  return r;
}

std::vector<double> ObjectDepthExtents(const Scene& scene, const Display& d, const DepthRetarget* retarget) {
  const Sim3d frame_from_world = retarget ? PlacedFromWorld(scene, d) : DisplayFromWorld(scene, d);
  std::vector<double> lo, hi;
  for (const Mesh& m : scene.meshes) {
    if (m.object_id < 1) continue;
    const size_t id = static_cast<size_t>(m.object_id);
    if (lo.size() <= id) {
      lo.resize(id + 1, std::numeric_limits<double>::infinity());
      hi.resize(id + 1, -std::numeric_limits<double>::infinity());
    }
    const Eigen::Vector3d offset = m.motion.OffsetAt(0);
    for (const Eigen::Vector3f& p : m.positions) {
      const Eigen::Vector3d q = frame_from_world * (m.world_from_object * p.cast<double>() + offset);
      const double z = retarget ? retarget->DisplayZ(q.z()) : q.z();
      lo[id] = std::min(lo[id], z);
      hi[id] = std::max(hi[id], z);
    }
  }
  std::vector<double> extent(lo.size(), 0.0);
  for (size_t i = 0; i < lo.size(); ++i) {
    if (hi[i] >= lo[i]) extent[i] = hi[i] - lo[i];
  }
  return extent;
}

RetargetQuality ScoreRetarget(const Scene& scene, const Display& d, const DepthRetarget* retarget,
                              const RetargetReference& ref, const RetargetQualityOptions& o) {
  o.Check();
  RetargetQuality q;
  const RayTracer tracer(scene, retarget ? PlacedFromWorld(scene, d) : DisplayFromWorld(scene, d));
  const RetargetedTracing tracing{retarget};
  const std::vector<cv::Mat>& truth = retarget ? ref.placed : ref.today;
  const int w = d.equivalent_width(), h = d.equivalent_height();
  const RenderedImage central = RenderView(tracer, d, ref.centre, w, h, tracing);
  q.blur_view = ApplyDepthBlur(central.colour, central.depth, d);
  q.blur_central = CompareImages(truth[0], q.blur_view, cv::Mat(), o.ssim);
  q.side_depth = RenderView(tracer, d, ref.eyes.front(), w, h, tracing).depth;
  q.object_depth_mm = ObjectDepthExtents(scene, d, retarget);
  if (!o.optical) return q;
  ModuleImages modules;
  for (int m = 0; m < d.num_modules(); ++m) modules.images.push_back(RenderModule(tracer, d, m, tracing).colour);
  const Emulator emulator(d);
  q.optical_view = emulator.Render(modules, ref.centre).image;
  q.optical_central = CompareImages(truth[0], q.optical_view, cv::Mat(), o.ssim);
  for (size_t e = 0; e < ref.eyes.size(); ++e) {
    q.optical_eyes.push_back(CompareImages(truth[e + 1], emulator.Render(modules, ref.eyes[e]).image, cv::Mat(), o.ssim));
  }
  return q;
}

}  // namespace lfd
