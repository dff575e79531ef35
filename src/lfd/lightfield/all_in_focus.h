#pragma once
// All-in-focus light field conversion (thesis 2.7.3 "light field rendering through geometry
// estimation", 4.5.2): the depth along every rendering ray of a module by coarse-to-fine plane
// sweeping in display space (depth_sweep.h), and the colour the ray's cameras see there —
// where plain conversion takes the screen point and doubles everything off the screen.

#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/display/display.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/depth_sweep.h"
#include "lfd/lightfield/scene_depth_range.h"

namespace lfd {

struct AllInFocusOptions {
  DepthSweepOptions sweep;
  // Display-space depth range swept (z in mm, z > 0 towards the viewers). Default: the
  // display's comfortable range, −comfortable_back … +comfortable_front, widened to the
  // scene's range (`scene_range`).
  std::optional<double> depth_min_mm, depth_max_mm;
  // Widen the range to the scene's, found from the first frame's cameras
  // (EstimateSceneDepthRange), with planes added so that the step at the screen stays that of
  // `sweep.planes` over the comfortable range (at most 4× as many). Not with retargeting,
  // which fits the scene into the comfortable range itself.
  bool scene_range = true;
  // Planes evenly in the cameras' disparity (PlaneSpacing, inverse depth from the rig's mean
  // display z) rather than in z; in z where the cameras do not stand in front of the range.
  bool inverse_depth = true;

  void Check() const;
};

// Reads an options file: {"depth_min_mm", "depth_max_mm", and the sweep options' keys}.
AllInFocusOptions AllInFocusOptionsFromJson(const JsonValue& json);
nlohmann::json AllInFocusOptionsToJson(const AllInFocusOptions& options);

// The rendering rays of one module: level-0 position (x, y) is the framebuffer position
// (x·step, y·step) — step 1: every pixel; 4: a view a quarter of the module's size.
class ModuleRays : public SweepRays {
 public:
  ModuleRays(const Display& display, int module, int step = 1) : display_(display), module_(module), step_(step) {}
  int width() const override { return (display_.module(module_).width() + step_ - 1) / step_; }
  int height() const override { return (display_.module(module_).height() + step_ - 1) / step_; }
  bool RayAt(double x, double y, Ray* ray) const override;

 private:
  const Display& display_;
  int module_, step_;
};

// Converts modules [first, last) of a display from a capture's frames. A module's sweep plan
// (its rays and their cameras, 48 bytes per ray) is built at its first conversion and kept for
// the next frames (kKeep: a render node), or dropped after it (kPerCall: one frame of many
// modules, where keeping 72 plans would take 2.2 GB). Per frame, Prepare builds the cameras'
// pyramids once and Convert runs each module's sweep on them.
class AllInFocusConverter {
 public:
  enum class Plans { kKeep, kPerCall };
  AllInFocusConverter(const ConversionGeometry& geometry, int first, int last, const AllInFocusOptions& options,
                      Plans plans = Plans::kKeep);

  // Depth retargeting from now on (thesis Algorithm 1): geometry.display_from_world is then
  // the placed frame's (PlacedFromWorld), depths are retargeted display z and every candidate
  // goes back through `retarget`; nullopt: none. From one function to the next (a video's
  // changes every frame) the plans are kept: they hold only what depends on the rays.
  void SetRetarget(const std::optional<DepthRetarget>& retarget);

  // Builds every module's plan now (kKeep), so that the first frame costs what later ones do;
  // with the scene's range still to find, at the first Prepare.
  void PlanAll();
  // The frame's pyramids, shared by every module (InputError on images of the wrong count,
  // type or size). At the first frame, the scene's depth range (AllInFocusOptions::scene_range).
  void Prepare(const std::vector<cv::Mat>& cameras);
  // Module `module`'s image and per-ray display depth (after Prepare).
  void Convert(int module, DepthSweepResult* result, DepthSweepTimings* timings = nullptr);
  // Module `module`'s colour at given depths (CV_32F display z per pixel): e.g. at the ray
  // tracer's true depth, the best the colour rule can do.
  void ColourAtDepth(int module, const cv::Mat& depth, cv::Mat* colour);

  // The range swept: final once a frame has been prepared (the scene's range is found then).
  double depth_min_mm() const { return depth_min_; }
  double depth_max_mm() const { return depth_max_; }
  int planes() const { return sweep_.planes; }
  const PlaneSpacing& spacing() const { return spacing_; }
  // The scene's range as found at the first frame (nullopt: not looked for, or not found).
  const std::optional<SceneDepthRange>& scene_depth_range() const { return scene_depth_range_; }
  const AllInFocusOptions& options() const { return options_; }
  const CameraPyramids& pyramids() const { return pyramids_; }

 private:
  // The module's plan, built when missing.
  const DepthSweepPlan& PlanOf(int module);
  void Release(int module);
  // The range, spacing and plane count from the options, the mapping and the scene's range.
  void UpdateRange();
  bool RangeFromScene() const;

  ConversionGeometry geometry_;
  AllInFocusOptions options_;
  Plans keep_;
  double depth_min_ = 0, depth_max_ = 0;
  DepthSweepOptions sweep_;  // the options' sweep with the plane count for the range
  PlaneSpacing spacing_;
  bool range_looked_for_ = false, plan_all_pending_ = false;
  std::optional<SceneDepthRange> scene_depth_range_;
  int first_ = 0;
  std::unique_ptr<DepthToScene> mapping_;
  std::vector<std::unique_ptr<ModuleRays>> rays_;
  std::vector<std::unique_ptr<DepthSweepPlan>> plans_;
  CameraPyramids pyramids_;
};

}  // namespace lfd
