#include "lfd/emulate/seen_modules.h"

#include "lfd/scene/renderers.h"

namespace lfd {

ModuleImages RenderModulesSeenFrom(const RayTracer& tracer, const Display& display, const Emulator& emulator,
                                   const Eigen::Vector3d& eye, int64_t* rays) {
  const std::vector<std::pair<int, int>> seen = emulator.ModuleColumnsSeen(eye);
  ModuleImages images;
  int64_t traced = 0;
  for (int m = 0; m < display.num_modules(); ++m) {
    const auto [u0, u1] = seen[static_cast<size_t>(m)];
    const ModuleProjection& module = display.module(m);
    if (u0 >= u1) {
      images.images.emplace_back(module.height(), module.width(), CV_8UC3, cv::Scalar(0, 0, 0));
      continue;
    }
    images.images.push_back(RenderModuleColumns(tracer, display, m, u0, u1).colour);
    traced += static_cast<int64_t>(u1 - u0) * module.height();
  }
  if (rays) *rays = traced;
  return images;
}

}  // namespace lfd
