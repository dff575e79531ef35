#include "lfd/emulate/scene_retarget.h"

#include "lfd/display/placement.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/retarget/capture_retarget.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/error.h"
#include "lfd/util/json.h"

namespace lfd {

RetargetChoice ParseRetargetChoice(const std::string& value, const std::string& options_file) {
  RetargetChoice c;
  if (!options_file.empty()) c.options = RetargetOptionsFromJson(JsonValue::Load(options_file));
  if (value.size() > 5 && value.substr(value.size() - 5) == ".json") {
    const JsonValue j = JsonValue::Load(value);
    c.given = DepthRetarget::FromJson(j.Has("retarget") ? j.Get("retarget") : j);
    c.mode = RetargetMode::kAdaptive;  // whatever made it; it is used as given
    return c;
  }
  c.mode = ParseRetargetMode(value, "--retarget");
  return c;
}

RetargetRanges SceneRetargetRanges(const Scene& scene, const Display& display) {
  const auto [far, near] = RoiDepthRange(scene.roi, PlacedFromWorld(scene, display));
  return MakeRetargetRanges(display, far, near);
}

DepthSaliency SceneSaliency(const Scene& scene, const Display& display, const RetargetRanges& ranges,
                            const SaliencyOptions& options, int frame) {
  return SceneSaliency(RayTracer(scene, PlacedFromWorld(scene, display), frame), display, ranges, options);
}

DepthSaliency SceneSaliency(const RayTracer& placed_tracer, const Display& display, const RetargetRanges& ranges,
                            const SaliencyOptions& options) {
  std::vector<SaliencyView> views;
  for (int m : SaliencyModules(display)) {
    RenderedImage r = RenderModule(placed_tracer, display, m);
    views.push_back({r.colour, r.depth});
  }
  return MeasureSaliency(views, ranges.scene_far, ranges.scene_near, display.observer().z(), options);
}

SceneRetarget RetargetScene(const Scene& scene, const Display& display, const RetargetChoice& choice, int frame) {
  SceneRetarget out;
  out.mode = choice.mode;
  if (!choice.active()) return out;
  out.ranges = SceneRetargetRanges(scene, display);
  if (choice.given) {
    out.result = RetargetResult{*choice.given, std::nullopt, {}};
    return out;
  }
  std::optional<DepthSaliency> saliency;
  if (choice.mode == RetargetMode::kAdaptive) {
    saliency = SceneSaliency(scene, display, out.ranges, choice.options.saliency, frame);
  }
  out.result = MakeRetarget(choice.mode, display, out.ranges, saliency, choice.options);
  return out;
}

CaptureRetargetGeometry CaptureRetargetGeometryOf(const Display& d, const CaptureFolder& capture,
                                                  const std::string& capture_name) {
  if (capture.display_from_world) {
    CaptureFrameReader reader(capture);
    return MakePlacedCaptureRetargetGeometry(d, capture.rig, *capture.display_from_world, reader.Read(0));
  }
  LFD_REQUIRE(capture.rig.roi.has_value(),
              "{}: retargeting needs the capture's region of interest (the rig's \"roi\") or an explicit "
              "display_from_world", capture_name);
  return MakeCaptureRetargetGeometry(d, capture.rig, *capture.rig.roi, capture.behind_screen_fraction, capture.pitch_deg);
}

}  // namespace lfd
