#include "lfd/lightfield/all_in_focus.h"

#include "lfd/display/display_geometry.h"
#include "lfd/util/error.h"

namespace lfd {

void AllInFocusOptions::Check() const {
  sweep.Check();
  for (const auto* v : {&depth_min_mm, &depth_max_mm}) {
    LFD_REQUIRE(!v->has_value() || std::isfinite(**v), "all-in-focus option {}: expected a finite number",
                v == &depth_min_mm ? "depth_min_mm" : "depth_max_mm");
  }
  if (depth_min_mm && depth_max_mm) {
    LFD_REQUIRE(*depth_min_mm < *depth_max_mm,
                "all-in-focus options depth_min_mm = {} and depth_max_mm = {}: the depth range is empty, expected "
                "depth_min_mm < depth_max_mm",
                *depth_min_mm, *depth_max_mm);
  }
}

AllInFocusOptions AllInFocusOptionsFromJson(const JsonValue& json) {
  if (!json.IsObject()) json.Fail("an object of all-in-focus options");
  AllInFocusOptions o;
  o.sweep = DepthSweepOptionsFromJson(json, DepthSweepOptions(),
                                      {"depth_min_mm", "depth_max_mm", "scene_range", "inverse_depth"});
  if (auto j = json.Find("depth_min_mm")) o.depth_min_mm = j->AsDouble();
  if (auto j = json.Find("depth_max_mm")) o.depth_max_mm = j->AsDouble();
  if (auto j = json.Find("scene_range")) o.scene_range = j->AsBool();
  if (auto j = json.Find("inverse_depth")) o.inverse_depth = j->AsBool();
  try {
    o.Check();
  } catch (const InputError& e) {
    ThrowInputError("{}: {}", json.source(), e.what());
  }
  return o;
}

nlohmann::json AllInFocusOptionsToJson(const AllInFocusOptions& o) {
  nlohmann::json j = DepthSweepOptionsToJson(o.sweep);
  // The ends as given (a run reads them back to the same sweep); an end left open is the
  // comfortable range's, widened to the scene's at the first frame (scene_range).
  if (o.depth_min_mm) j["depth_min_mm"] = *o.depth_min_mm;
  if (o.depth_max_mm) j["depth_max_mm"] = *o.depth_max_mm;
  j["scene_range"] = o.scene_range;
  j["inverse_depth"] = o.inverse_depth;
  return j;
}

bool ModuleRays::RayAt(double x, double y, Ray* ray) const {
  const auto r = RenderingRayOfPixel(display_, module_, Eigen::Vector2d(x * step_, y * step_));
  if (!r) return false;
  *ray = *r;
  return true;
}

AllInFocusConverter::AllInFocusConverter(const ConversionGeometry& geometry, int first, int last,
                                         const AllInFocusOptions& options, Plans plans)
    : geometry_(geometry), options_(options), keep_(plans), first_(first),
      mapping_(std::make_unique<DisplayDepthToScene>(geometry.display_from_world.Inverse())) {
  LFD_REQUIRE(geometry.display && geometry.rig, "all-in-focus: a display and a rig are needed");
  const Display& d = *geometry.display;
  LFD_REQUIRE(first >= 0 && last <= d.num_modules() && first < last, "all-in-focus: modules {}:{} out of range 0:{}",
              first, last, d.num_modules());
  options_.Check();
  UpdateRange();
  for (const Camera& c : geometry.rig->cameras) {
    LFD_REQUIRE(!c.HasDistortion(),
                "all-in-focus: camera {} has lens distortion; undistort its images (and zero its coefficients) first",
                c.name);
  }
  LFD_REQUIRE(geometry.rig->cameras.size() >= 2, "all-in-focus: rig {} has {} camera(s), expected at least 2",
              geometry.rig->name, geometry.rig->cameras.size());
  for (int m = first; m < last; ++m) {
    options_.sweep.CheckFor(d.module(m).width(), d.module(m).height());
    rays_.push_back(std::make_unique<ModuleRays>(d, m));
  }
  plans_.resize(rays_.size());
}

const DepthSweepPlan& AllInFocusConverter::PlanOf(int module) {
  const int k = module - first_;
  LFD_REQUIRE(k >= 0 && k < static_cast<int>(plans_.size()), "all-in-focus: module {} is not among the converter's {}:{}",
              module, first_, first_ + static_cast<int>(plans_.size()));
  auto& plan = plans_[static_cast<size_t>(k)];
  if (!plan) {
    plan = std::make_unique<DepthSweepPlan>(*rays_[static_cast<size_t>(k)], *mapping_, *geometry_.rig, depth_min_,
                                            depth_max_, sweep_, spacing_);
  }
  return *plan;
}

bool AllInFocusConverter::RangeFromScene() const {
  const bool retargeted = dynamic_cast<const RetargetedDepthToScene*>(mapping_.get()) != nullptr;
  return options_.scene_range && !retargeted && !(options_.depth_min_mm && options_.depth_max_mm);
}

void AllInFocusConverter::UpdateRange() {
  const Display& d = *geometry_.display;
  // The range the options give (each end the option's or the comfortable range's), then each
  // end the options leave open widened to the scene's.
  const double given_min = options_.depth_min_mm.value_or(-d.comfortable_back_mm());
  const double given_max = options_.depth_max_mm.value_or(d.comfortable_front_mm());
  depth_min_ = given_min;
  depth_max_ = given_max;
  if (RangeFromScene() && scene_depth_range_) {
    if (!options_.depth_min_mm) depth_min_ = std::min(depth_min_, scene_depth_range_->depth_min);
    // Never as far as the observer line, where the rendering rays start.
    if (!options_.depth_max_mm) depth_max_ = std::max(depth_max_, std::min(scene_depth_range_->depth_max, 0.5 * d.observer().z()));
  }
  const bool widened = depth_min_ < given_min || depth_max_ > given_max;
  LFD_REQUIRE(depth_min_ < depth_max_, "all-in-focus depth range {} … {} mm: expected depth_min_mm < depth_max_mm",
              depth_min_, depth_max_);
  // The rendering rays start on the observer line in front of the screen: the range must end
  // before it.
  LFD_REQUIRE(depth_max_ < d.observer().z(),
              "all-in-focus option depth_max_mm = {}: expected less than the observer distance {} mm", depth_max_,
              d.observer().z());
  const double origin = MeanCameraDisplayZ(geometry_);
  spacing_ = {};
  // Inverse depth only where every plane lies before the cameras.
  if (options_.inverse_depth && origin > depth_max_) spacing_.inverse_origin = origin;
  sweep_ = options_.sweep;
  if (widened) {
    // The step kept: as many more planes as the range is wider, in the spacing's measure, than
    // the one the options give, in whole coarsest-level steps, at most 4×.
    auto measure = [&](double z) { return spacing_.inverse_origin ? 1.0 / (*spacing_.inverse_origin - z) : z; };
    const double ratio = (measure(depth_max_) - measure(depth_min_)) / (measure(given_max) - measure(given_min));
    const int unit = 1 << (sweep_.levels - 1);
    const int planes = static_cast<int>(std::ceil(std::min(4.0, ratio) * sweep_.planes / unit)) * unit;
    sweep_.planes = std::max(sweep_.planes, planes);
  }
}

void AllInFocusConverter::SetRetarget(const std::optional<DepthRetarget>& retarget) {
  if (auto* radial = dynamic_cast<RetargetedDepthToScene*>(mapping_.get());
      radial && retarget && retarget->centre() == radial->retarget().centre()) {
    // The plans hold what depends only on the rays (the radial form, depth_sweep.h); a sweep
    // reads the function's σ per plane when it runs.
    radial->SetRetarget(*retarget);
    return;
  }
  for (auto& plan : plans_) plan.reset();
  const Sim3d world_from_frame = geometry_.display_from_world.Inverse();
  if (retarget) {
    mapping_ = std::make_unique<RetargetedDepthToScene>(world_from_frame, *retarget);
  } else {
    mapping_ = std::make_unique<DisplayDepthToScene>(world_from_frame);
  }
  UpdateRange();
}

void AllInFocusConverter::PlanAll() {
  if (RangeFromScene() && !range_looked_for_) {
    plan_all_pending_ = true;  // the plans depend on the range the first frame gives
    return;
  }
  for (int m = first_; m < first_ + static_cast<int>(plans_.size()); ++m) PlanOf(m);
}

void AllInFocusConverter::Release(int module) {
  if (keep_ == Plans::kPerCall) plans_[static_cast<size_t>(module - first_)].reset();
}

void AllInFocusConverter::Prepare(const std::vector<cv::Mat>& cameras) {
  pyramids_.Build(*geometry_.rig, cameras, options_.sweep);
  if (RangeFromScene() && !range_looked_for_) {
    range_looked_for_ = true;
    const Display& d = *geometry_.display;
    scene_depth_range_ = EstimateSceneDepthRange(geometry_, pyramids_, -d.comfortable_back_mm(), d.comfortable_front_mm());
    const double min = depth_min_, max = depth_max_;
    const int planes = sweep_.planes;
    UpdateRange();
    if (depth_min_ != min || depth_max_ != max || sweep_.planes != planes) {
      for (auto& plan : plans_) plan.reset();
    }
  }
  if (plan_all_pending_) {
    plan_all_pending_ = false;
    PlanAll();
  }
}

void AllInFocusConverter::ColourAtDepth(int module, const cv::Mat& depth, cv::Mat* colour) {
  LFD_REQUIRE(pyramids_.cameras() > 0, "all-in-focus: Prepare a frame before converting");
  PlanOf(module).ColourAtDepth(pyramids_, depth, colour);
  Release(module);
}

void AllInFocusConverter::Convert(int module, DepthSweepResult* result, DepthSweepTimings* timings) {
  LFD_REQUIRE(pyramids_.cameras() > 0, "all-in-focus: Prepare a frame before converting");
  PlanOf(module).Sweep(pyramids_, result, timings);
  Release(module);
}

}  // namespace lfd
