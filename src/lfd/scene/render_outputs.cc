#include "lfd/scene/render_outputs.h"

#include <fmt/format.h>

#include "lfd/capture/rig_json.h"
#include "lfd/geometry/transform_json.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/log.h"
#include "lfd/util/parallel.h"
#include "lfd/util/progress.h"

namespace lfd {
namespace {

nlohmann::json PlacementJson(const Scene& scene) {
  nlohmann::json j = {{"behind_screen_fraction", scene.behind_screen_fraction},
                      {"pitch_deg", scene.placement_pitch_deg}};
  if (scene.display_from_world) j["display_from_world"] = Sim3ToJson(*scene.display_from_world);
  return j;
}

}  // namespace

Rig PlaceRigInScene(const Rig& rig, const Scene& scene) {
  LFD_REQUIRE(rig.unit == "m", "rig {}: captures of scenes need a rig in metres, got unit \"{}\"", rig.name,
              rig.unit);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Camera& c : rig.cameras) centroid += c.Centre();
  centroid /= static_cast<double>(rig.cameras.size());
  const Eigen::Vector3d shift = scene.viewpoint - centroid;
  Rig placed = rig;
  for (Camera& c : placed.cameras) {
    // x_cam = R·(x_world − shift) + t
    c.camera_from_world.translation -= c.camera_from_world.rotation * shift;
  }
  placed.roi = scene.roi;
  return placed;
}

Rig PlaceRigOnObserverLine(const Rig& rig, const Scene& scene, const Display& display) {
  LFD_REQUIRE(rig.unit == "m", "rig {}: captures of scenes need a rig in metres, got unit \"{}\"", rig.name,
              rig.unit);
  const double distance = RigDistance(rig, Eigen::Vector3d::Zero());
  LFD_REQUIRE(distance > 0, "rig {}: the cameras stand at the rig's origin; cannot place them on an observer line",
              rig.name);
  const Sim3d display_from_rig(display.observer().z() / distance, Eigen::Quaterniond::Identity(),
                               Eigen::Vector3d::Zero());
  const Sim3d world_from_rig = DisplayFromWorld(scene, display).Inverse() * display_from_rig;
  const Eigen::Quaterniond rig_from_world_rotation = world_from_rig.rotation.inverse();
  Rig placed = rig;
  for (Camera& c : placed.cameras) {
    const Eigen::Vector3d centre = world_from_rig * c.Centre();
    c.camera_from_world.rotation = (c.camera_from_world.rotation * rig_from_world_rotation).normalized();
    c.camera_from_world.translation = -(c.camera_from_world.rotation * centre);
  }
  placed.roi = scene.roi;
  return placed;
}

void WriteRigCapture(const Scene& scene, const Rig& placed_rig, int frames, const std::filesystem::path& out,
                     const PixelSampling& sampling) {
  LFD_REQUIRE(frames >= 1 && frames <= 100000, "--frames: expected 1…100000, got {}", frames);
  StagingFolder staging(out, output_kind::kCapture);
  ProgressReporter progress("render-rig", static_cast<int64_t>(frames) * placed_rig.cameras.size());
  nlohmann::json names = nlohmann::json::array();
  for (const Camera& c : placed_rig.cameras) names.push_back(c.name);
  for (int f = 0; f < frames; ++f) {
    const RayTracer tracer(scene, Sim3d(), f);
    const std::filesystem::path folder = staging.path() / "frames" / fmt::format("{:06d}", f);
    // Cameras in parallel as well as pixels, so PNG encoding overlaps tracing; at most one
    // image per worker is held.
    ParallelFor(static_cast<int64_t>(placed_rig.cameras.size()), 1, [&](int64_t begin, int64_t end, int) {
      for (int64_t c = begin; c < end; ++c) {
        const Camera& camera = placed_rig.cameras[static_cast<size_t>(c)];
        const RenderedImage image = RenderCamera(tracer, camera, sampling);
        WritePng(folder / (camera.name + ".png"), image.colour);
        WritePfm(folder / (camera.name + ".depth.pfm"), image.depth);
        progress.Advance();
      }
    });
  }
  WriteRigFile(placed_rig, staging.path() / "rig.json");
  WriteJsonFile(staging.path() / "capture.json",
                {{"format", "lfd-capture"},
                 {"version", 1},
                 {"scene", scene.name},
                 {"frames", frames},
                 {"cameras", names},
                 {"rig", "rig.json"},
                 {"colour", "frames/{frame:06d}/{camera}.png"},
                 {"depth", "frames/{frame:06d}/{camera}.depth.pfm"},
                 {"depth_unit", "camera-frame z in the rig's world unit (m); +inf where nothing was hit"},
                 {"pixel_samples", sampling.per_axis * sampling.per_axis},
                 {"placement", PlacementJson(scene)}});
  progress.Done();
  staging.Commit();
}

void WriteDisplayRender(const Scene& scene, const Display& display, int first, int last,
                        const std::filesystem::path& out, const DepthRetarget* retarget,
                        const PixelSampling& sampling) {
  LFD_REQUIRE(first >= 0 && last <= display.num_modules() && first < last,
              "--modules {}:{}: expected a range within 0:{} (display {} has {} modules)", first, last,
              display.num_modules(), display.name(), display.num_modules());
  // The tracer's frame: the display's, or the placed frame that the retargeting maps.
  const Sim3d frame_from_world = retarget ? PlacedFromWorld(scene, display) : DisplayFromWorld(scene, display);
  const RayTracer tracer(scene, frame_from_world, 0);
  const RetargetedTracing tracing{retarget};
  StagingFolder staging(out, output_kind::kModuleImages);
  ProgressReporter progress("render-display", last - first);
  // Modules in parallel as well as pixels (encoding overlaps tracing); at most one module
  // image per worker is held, never the whole range.
  ParallelFor(last - first, 1, [&](int64_t begin, int64_t end, int) {
    for (int64_t i = begin; i < end; ++i) {
      const int m = first + static_cast<int>(i);
      const RenderedImage image = RenderModule(tracer, display, m, tracing, sampling);
      WritePng(staging.path() / fmt::format("module_{:03d}.png", m), image.colour);
      WritePfm(staging.path() / fmt::format("module_{:03d}.depth.pfm", m), image.depth);
      progress.Advance();
    }
  });
  nlohmann::json render = {{"format", "lfd-display-render"},
                           {"version", 1},
                           {"scene", scene.name},
                           {"display", display.name()},
                           {"modules", {first, last}},
                           {"colour", "module_{module:03d}.png"},
                           {"depth", "module_{module:03d}.depth.pfm"},
                           {"depth_unit", "display-space z in mm; +inf where nothing was hit; NaN where the "
                                          "module pixel's light misses the screen"},
                           {"pixel_samples", sampling.per_axis * sampling.per_axis}};
  if (retarget) {
    render["placed_from_world"] = Sim3ToJson(frame_from_world);
    render["retarget"] = "retarget.json";
    WriteJsonFile(staging.path() / "retarget.json", retarget->ToJson());
  } else {
    render["display_from_world"] = Sim3ToJson(frame_from_world);
  }
  WriteJsonFile(staging.path() / "render.json", render);
  progress.Done();
  staging.Commit();
}

void WriteEyeView(const Scene& scene, const Display& display, const Eigen::Vector3d& eye, int width,
                  int height, const std::filesystem::path& png, const std::filesystem::path& depth_out,
                  const DepthRetarget* retarget, const PixelSampling& sampling) {
  const RayTracer tracer(scene, retarget ? PlacedFromWorld(scene, display) : DisplayFromWorld(scene, display), 0);
  const RenderedImage image = RenderView(tracer, display, eye, width, height, RetargetedTracing{retarget}, sampling);
  WritePng(png, image.colour);
  if (!depth_out.empty()) WritePfm(depth_out, image.depth);
}

}  // namespace lfd
