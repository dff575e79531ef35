#pragma once
// Retargeting set up for a synthetic scene or a capture — what `--retarget` means for the
// commands that take it and for `lfd serve`'s jobs: a mode, computed for the scene or the
// capture, or a retarget.json written earlier (so a conversion and its ground truth can share
// one function). Here, beside the ray tracer, not in lfd_retarget, which a render node links
// without Embree.

#include <optional>
#include <string>

#include "lfd/display/display.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/retarget/capture_retarget.h"
#include "lfd/retarget/retarget_function.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/scene.h"

namespace lfd {

struct RetargetChoice {
  RetargetMode mode = RetargetMode::kNone;
  std::optional<DepthRetarget> given;  // from a retarget.json
  RetargetOptions options;
  bool active() const { return mode != RetargetMode::kNone || given.has_value(); }
};

// `value`: none | fill | linear | log | adaptive | FILE.json (a retarget.json, or an analysis
// JSON with a "retarget" member); `options_file`: RetargetOptions as JSON, or empty.
RetargetChoice ParseRetargetChoice(const std::string& value, const std::string& options_file);

struct SceneRetarget {
  RetargetMode mode = RetargetMode::kNone;
  RetargetRanges ranges;
  std::optional<RetargetResult> result;  // none: the scene keeps today's placement
  const DepthRetarget* retarget() const { return result ? &result->retarget : nullptr; }
};

// The scene's placed depth range (its region of interest at the screen-filling scale).
RetargetRanges SceneRetargetRanges(const Scene& scene, const Display& display);

// Saliency of a synthetic scene: the ray-traced views of the central and two lateral modules
// of the placed scene at `frame` (what the front end estimates from cameras, here exact).
DepthSaliency SceneSaliency(const Scene& scene, const Display& display, const RetargetRanges& ranges,
                            const SaliencyOptions& options, int frame = 0);
// The same from a tracer already baked in the placed frame (PlacedFromWorld), for a caller
// that traces more through it.
DepthSaliency SceneSaliency(const RayTracer& placed_tracer, const Display& display, const RetargetRanges& ranges,
                            const SaliencyOptions& options);

// The function for a synthetic scene; adaptive measures its saliency with SceneSaliency.
SceneRetarget RetargetScene(const Scene& scene, const Display& display, const RetargetChoice& choice, int frame = 0);

// A capture's retargeting geometry: its region of interest placed at the screen-filling scale,
// or with an explicit display_from_world that placement and the depth range its first frame's
// cameras see (MakePlacedCaptureRetargetGeometry); InputError naming `capture_name` when the
// capture has neither.
CaptureRetargetGeometry CaptureRetargetGeometryOf(const Display& display, const CaptureFolder& capture,
                                                  const std::string& capture_name);

}  // namespace lfd
