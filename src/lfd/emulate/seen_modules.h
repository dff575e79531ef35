#pragma once
// What one eye needs of a synthetic scene's module images: each module rendered only in the
// framebuffer columns the emulator samples for that eye (Emulator::ModuleColumnsSeen), black
// elsewhere — the emulated view is the same as from every module rendered whole, at a
// fraction of the rays (for interactive scenes re-rendered every frame, `lfd interact play`).

#include <Eigen/Core>

#include "lfd/display/display.h"
#include "lfd/emulate/emulator.h"
#include "lfd/emulate/module_images.h"
#include "lfd/scene/ray_tracer.h"

namespace lfd {

// `tracer` baked in the display frame. *rays, when given, receives the number of columns traced × rows.
ModuleImages RenderModulesSeenFrom(const RayTracer& tracer, const Display& display, const Emulator& emulator,
                                   const Eigen::Vector3d& eye, int64_t* rays = nullptr);

}  // namespace lfd
