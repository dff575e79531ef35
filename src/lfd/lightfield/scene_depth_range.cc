#include "lfd/lightfield/scene_depth_range.h"

#include <algorithm>
#include <cmath>

#include "lfd/util/error.h"

namespace lfd {
namespace {

// A camera's pixel rays every `step` pixels, in the display frame.
class DisplayFrameCameraRays : public SweepRays {
 public:
  DisplayFrameCameraRays(const Camera& camera, const Sim3d& display_from_world, int step)
      : camera_(camera), display_from_world_(display_from_world), step_(step) {}
  int width() const override { return camera_.width / step_; }
  int height() const override { return camera_.height / step_; }
  bool RayAt(double x, double y, Ray* ray) const override {
    const Ray r = camera_.RayOfPixel(Eigen::Vector2d(x * step_, y * step_));
    const Eigen::Vector3d a = display_from_world_ * r.origin, b = display_from_world_ * (r.origin + r.direction);
    *ray = {a, (b - a).normalized()};
    return ray->direction.z() < -1e-6;  // towards the screen
  }

 private:
  const Camera& camera_;
  Sim3d display_from_world_;
  int step_;
};

}  // namespace

void SceneDepthRangeOptions::Check() const {
  LFD_REQUIRE(pixel_step >= 1 && pixel_step <= 64, "scene depth range option pixel_step = {}: expected 1 to 64", pixel_step);
  LFD_REQUIRE(cameras >= 1 && cameras <= 255, "scene depth range option cameras = {}: expected 1 to 255", cameras);
  LFD_REQUIRE(planes >= 8 && planes <= 1024, "scene depth range option planes = {}: expected 8 to 1024", planes);
  LFD_REQUIRE(std::isfinite(far_factor) && far_factor > 1 && far_factor <= 1000,
              "scene depth range option far_factor = {}: expected more than 1, at most 1000", far_factor);
  LFD_REQUIRE(tail >= 0 && tail < 0.5, "scene depth range option tail = {}: expected 0 to 0.5", tail);
  LFD_REQUIRE(min_share >= 0 && min_share <= 1, "scene depth range option min_share = {}: expected 0 to 1", min_share);
  LFD_REQUIRE(max_cost > 0 && max_cost <= 1, "scene depth range option max_cost = {}: expected more than 0, at most 1",
              max_cost);
}

double MeanCameraDisplayZ(const ConversionGeometry& geometry) {
  double z = 0;
  for (const Camera& c : geometry.rig->cameras) z += (geometry.display_from_world * c.Centre()).z();
  return z / static_cast<double>(geometry.rig->cameras.size());
}

std::optional<SceneDepthRange> EstimateSceneDepthRange(const ConversionGeometry& geometry,
                                                       const CameraPyramids& pyramids, double within_min,
                                                       double within_max, const SceneDepthRangeOptions& options) {
  options.Check();
  const Rig& rig = *geometry.rig;
  for (const Camera& c : rig.cameras) {
    LFD_REQUIRE(!c.HasDistortion(),
                "scene depth range: camera {} has lens distortion; undistort its images (and zero its coefficients) first",
                c.name);
  }
  double nearest_camera = std::numeric_limits<double>::infinity();
  for (const Camera& c : rig.cameras) nearest_camera = std::min(nearest_camera, (geometry.display_from_world * c.Centre()).z());
  if (!(nearest_camera > 0)) return std::nullopt;  // cameras behind the screen: no "in front" to sweep from
  const double origin = MeanCameraDisplayZ(geometry);
  const double near = 0.5 * nearest_camera, far = origin - options.far_factor * origin;
  DepthSweepOptions sweep;
  sweep.levels = 1;
  sweep.finest_level = 0;
  sweep.planes = options.planes;
  sweep.median_size = 3;
  sweep.margins = true;  // rays the costs cannot place are left out
  sweep.cameras = std::min<int>(4, static_cast<int>(rig.cameras.size()));
  const DisplayDepthToScene mapping(geometry.display_from_world.Inverse());
  const PlaneSpacing spacing{origin};
  std::vector<float> depths;
  int64_t sampled = 0;
  const int n = std::min<int>(options.cameras, static_cast<int>(rig.cameras.size()));
  const double max_cost = options.max_cost * (sweep.luminance_weight + sweep.census_weight);
  for (int k = 0; k < n; ++k) {
    const int index = n == 1 ? static_cast<int>(rig.cameras.size()) / 2
                             : static_cast<int>(std::lround(k * (rig.cameras.size() - 1.0) / (n - 1)));
    const DisplayFrameCameraRays rays(rig.cameras[static_cast<size_t>(index)], geometry.display_from_world,
                                      options.pixel_step);
    if (rays.width() < 2 || rays.height() < 2) continue;
    const DepthSweepPlan plan(rays, mapping, rig, far, near, sweep, spacing);
    const double end_far = plan.PlaneDepth(0, 1), end_near = plan.PlaneDepth(0, sweep.planes - 2);
    DepthSweepResult result;
    plan.Sweep(pyramids, &result);
    for (int j = 0; j < result.depth.rows; ++j) {
      for (int i = 0; i < result.depth.cols; ++i) {
        sampled += std::isfinite(result.depth.at<float>(j, i));
        const float z = result.depth.at<float>(j, i), cost = result.cost.at<float>(j, i);
        const float margin = result.margin.at<float>(j, i);
        // A ray whose depth lies within a plane of either end of the wide range lies beyond it
        // (the sky) or could not be told (a plain area's ties go to the first plane).
        const bool inside = z > end_far && z < end_near;
        if (inside && std::isfinite(cost) && cost <= max_cost && margin >= options.min_margin) depths.push_back(z);
      }
    }
  }
  if (depths.size() < 100) return std::nullopt;
  std::sort(depths.begin(), depths.end());
  const size_t skip = static_cast<size_t>(options.tail * static_cast<double>(depths.size()));
  SceneDepthRange range;
  range.depth_min = depths[skip];
  range.depth_max = depths[depths.size() - 1 - skip];
  range.rays = static_cast<int>(depths.size());
  // Content beyond `within` counts only where it covers an area: at least `min_share` of the
  // rays sampled (matched ones, not the 1% at the end). A line of false matches — a horizontal
  // edge such as `default`'s horizon, which cameras in a row cannot place — does not.
  const auto beyond = [&](auto outside) {
    return static_cast<double>(std::count_if(depths.begin(), depths.end(), outside)) <
           options.min_share * static_cast<double>(sampled);
  };
  if (beyond([&](float z) { return z < within_min; })) range.depth_min = std::max(range.depth_min, within_min);
  if (beyond([&](float z) { return z > within_max; })) range.depth_max = std::min(range.depth_max, within_max);
  range.depth_min = std::min(range.depth_min, range.depth_max);
  return range;
}

}  // namespace lfd
