#pragma once
// The input both conversion benchmarks measure: one render node's share of lfd72 (modules
// 34–37, 4 × 800×600) and the 18 linear18 cameras (640×480) of the `default` scene, ray traced
// once, the rig on the observer line (every module pixel reads its cameras).
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/renderers.h"

namespace lfd::bench {

constexpr int kFirst = 34, kLast = 38;  // node 8 of lfd72

struct NodeCapture {
  Display display = LoadDisplayPreset("lfd72");
  Scene scene = MakeBuiltinScene("default");
  Rig rig = PlaceRigOnObserverLine(LoadRigPreset("linear18"), scene, display);
  ConversionGeometry geometry{&display, &rig, DisplayFromWorld(scene, display)};
  std::vector<cv::Mat> cameras;
  NodeCapture() {
    const RayTracer tracer(scene, Sim3d());
    // The ground truth's capture (3×3 rays a pixel), as `lfd scene render-rig` writes it.
    for (const Camera& c : rig.cameras) cameras.push_back(RenderCamera(tracer, c, PixelSampling::GroundTruth()).colour);
  }
};

}  // namespace lfd::bench
