#include "lfd/lightfield/depth_sweep.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <utility>

#include <opencv2/imgproc.hpp>


#include "lfd/lightfield/ray_search.h"
#include "lfd/util/check.h"
#include "lfd/util/error.h"
#include "lfd/util/parallel.h"
#include "lfd/util/timer.h"

namespace lfd {

// ---------------------------------------------------------------------------------- options

void DepthSweepOptions::Check() const {
  LFD_REQUIRE(levels >= 1 && levels <= 12, "all-in-focus option levels = {}: expected 1 to 12", levels);
  LFD_REQUIRE(planes >= 2 && planes <= 65536, "all-in-focus option planes = {}: expected 2 to 65536", planes);
  LFD_REQUIRE((planes >> (levels - 1)) >= 2,
              "all-in-focus options planes = {} and levels = {}: the coarsest level would have {} planes, expected "
              "at least 2 (planes ≥ 2^levels)",
              planes, levels, planes >> (levels - 1));
  LFD_REQUIRE(finest_level >= 0 && finest_level < levels,
              "all-in-focus option finest_level = {}: expected 0 to levels − 1 = {}", finest_level, levels - 1);
  LFD_REQUIRE(refine_radius >= 1 && refine_radius <= 64, "all-in-focus option refine_radius = {}: expected 1 to 64",
              refine_radius);
  LFD_REQUIRE(census_width % 2 == 1 && census_height % 2 == 1 && census_width >= 1 && census_height >= 1 &&
                  census_width * census_height >= 2 && census_width * census_height - 1 <= 64,
              "all-in-focus options census_width × census_height = {}×{}: expected odd sides with at most 64 "
              "neighbours",
              census_width, census_height);
  LFD_REQUIRE(std::isfinite(luminance_weight) && luminance_weight >= 0,
              "all-in-focus option luminance_weight = {}: expected ≥ 0", luminance_weight);
  LFD_REQUIRE(std::isfinite(census_weight) && census_weight >= 0, "all-in-focus option census_weight = {}: expected ≥ 0",
              census_weight);
  LFD_REQUIRE(luminance_weight + census_weight > 0,
              "all-in-focus options luminance_weight and census_weight are both 0: expected one of them > 0");
  LFD_REQUIRE(std::isfinite(luminance_lambda) && luminance_lambda > 0,
              "all-in-focus option luminance_lambda = {}: expected > 0", luminance_lambda);
  LFD_REQUIRE(std::isfinite(census_lambda) && census_lambda > 0, "all-in-focus option census_lambda = {}: expected > 0",
              census_lambda);
  LFD_REQUIRE(median_size >= 1 && median_size % 2 == 1 && median_size <= 7,
              "all-in-focus option median_size = {}: expected 1, 3, 5 or 7", median_size);
  LFD_REQUIRE(std::isfinite(plain_margin) && plain_margin >= 0 && plain_margin <= 2,
              "all-in-focus option plain_margin = {}: expected 0 (never) to 2", plain_margin);
  LFD_REQUIRE(cameras >= 2 && cameras <= DepthSweepPlan::kMaxCameras,
              "all-in-focus option cameras = {}: expected 2 to {}", cameras, DepthSweepPlan::kMaxCameras);
}

void DepthSweepOptions::CheckFor(int width, int height) const {
  Check();
  const int coarse_w = (width + (1 << (levels - 1)) - 1) >> (levels - 1);
  const int coarse_h = (height + (1 << (levels - 1)) - 1) >> (levels - 1);
  LFD_REQUIRE(width >= 1 && height >= 1 && (1 << (levels - 1)) * 2 <= std::min(width, height),
              "all-in-focus option levels = {}: a {}×{} batch of rays allows at most {} levels (its coarsest level "
              "would be {}×{})",
              levels, width, height,
              std::max(1, static_cast<int>(std::floor(std::log2(std::max(1, std::min(width, height)) / 2.0))) + 1),
              coarse_w, coarse_h);
}

DepthSweepOptions DepthSweepOptionsFromJson(const JsonValue& json, DepthSweepOptions o,
                                            const std::vector<std::string_view>& also_allowed) {
  if (!json.IsObject()) json.Fail("an object of all-in-focus options");
  std::vector<std::string_view> keys = {"levels",        "planes",           "refine_radius",   "census_width",
                                        "census_height", "luminance_weight", "census_weight",   "luminance_lambda",
                                        "census_lambda", "median_size",      "edge_candidates", "finest_level",
                                        "cameras",       "plain_margin",     "smooth_interpolation",
                                        "margins"};
  keys.insert(keys.end(), also_allowed.begin(), also_allowed.end());
  json.ExpectOnlyKeys(keys);
  auto get_int = [&](const char* key, int* v) {
    if (auto j = json.Find(key)) *v = j->AsInt();
  };
  auto get_double = [&](const char* key, double* v) {
    if (auto j = json.Find(key)) *v = j->AsDouble();
  };
  get_int("levels", &o.levels);
  get_int("planes", &o.planes);
  get_int("refine_radius", &o.refine_radius);
  get_int("finest_level", &o.finest_level);
  get_int("census_width", &o.census_width);
  get_int("census_height", &o.census_height);
  get_double("luminance_weight", &o.luminance_weight);
  get_double("census_weight", &o.census_weight);
  get_double("luminance_lambda", &o.luminance_lambda);
  get_double("census_lambda", &o.census_lambda);
  get_int("median_size", &o.median_size);
  if (auto j = json.Find("edge_candidates")) o.edge_candidates = j->AsBool();
  if (auto j = json.Find("smooth_interpolation")) o.smooth_interpolation = j->AsBool();
  if (auto j = json.Find("margins")) o.margins = j->AsBool();
  get_int("cameras", &o.cameras);
  get_double("plain_margin", &o.plain_margin);
  try {
    o.Check();
  } catch (const InputError& e) {
    ThrowInputError("{}: {}", json.source(), e.what());
  }
  return o;
}

nlohmann::json DepthSweepOptionsToJson(const DepthSweepOptions& o) {
  return {{"levels", o.levels},
          {"planes", o.planes},
          {"refine_radius", o.refine_radius},
          {"finest_level", o.finest_level},
          {"census_width", o.census_width},
          {"census_height", o.census_height},
          {"luminance_weight", o.luminance_weight},
          {"census_weight", o.census_weight},
          {"luminance_lambda", o.luminance_lambda},
          {"census_lambda", o.census_lambda},
          {"median_size", o.median_size},
          {"edge_candidates", o.edge_candidates},
          {"cameras", o.cameras},
          {"plain_margin", o.plain_margin},
          {"smooth_interpolation", o.smooth_interpolation},
          {"margins", o.margins}};
}

// --------------------------------------------------------------------------------- pyramids

void CameraPyramids::Layout(const Rig& rig, int levels) {
  std::vector<std::pair<int, int>> sizes;
  for (const Camera& c : rig.cameras) sizes.emplace_back(c.width, c.height);
  if (levels == levels_ && sizes == layout_of_) return;
  levels_ = levels;
  layout_of_ = sizes;
  stores_.assign(static_cast<size_t>(levels), LevelStore());
  for (int l = 0; l < levels; ++l) {
    SweepImages& im = stores_[static_cast<size_t>(l)].images;
    im.cameras.resize(sizes.size());
    int64_t texels = 0;
    for (size_t i = 0; i < sizes.size(); ++i) {
      auto& [w, h] = sizes[i];
      // cv::pyrDown's size; a camera smaller than the pyramid keeps its last level.
      if (l > 0 && w >= 4 && h >= 4) {
        w = (w + 1) / 2;
        h = (h + 1) / 2;
      }
      SweepImages::Camera& c = im.cameras[i];
      c.width = w;
      c.height = h;
      c.scale = static_cast<float>(w) / static_cast<float>(rig.cameras[i].width);
      c.gray_offset = c.census_offset = static_cast<int32_t>(texels);
      c.bgr_offset = static_cast<int32_t>(3 * texels);
      texels += static_cast<int64_t>(w) * h;
    }
    LFD_REQUIRE(3 * texels + kSweepImagePadding < std::numeric_limits<int32_t>::max(),
                "all-in-focus: rig {}'s {} cameras hold {} pixels at pyramid level {}, more than the sweep addresses",
                rig.name, sizes.size(), texels, l);
    LevelStore& store = stores_[static_cast<size_t>(l)];
    store.gray.assign(static_cast<size_t>(texels) + kSweepImagePadding, 0);
    store.census.assign(static_cast<size_t>(texels), 0);
    if (l == 0) store.bgr.assign(static_cast<size_t>(3 * texels) + kSweepImagePadding, 0);
    im.gray = store.gray.data();
    im.census = store.census.data();
    im.bgr = l == 0 ? store.bgr.data() : nullptr;
  }
}

void CameraPyramids::Build(const Rig& rig, const std::vector<cv::Mat>& images, const DepthSweepOptions& options) {
  options.Check();
  LFD_REQUIRE(images.size() == rig.cameras.size(), "all-in-focus: {} camera images for the {} cameras of rig {}",
              images.size(), rig.cameras.size(), rig.name);
  for (size_t i = 0; i < images.size(); ++i) {
    const Camera& c = rig.cameras[i];
    LFD_REQUIRE(images[i].type() == CV_8UC3 && images[i].cols == c.width && images[i].rows == c.height,
                "all-in-focus: camera {}'s image is {}×{} (type {}), expected 8-bit BGR {}×{}", c.name, images[i].cols,
                images[i].rows, images[i].type(), c.width, c.height);
    LFD_REQUIRE(c.width >= 2 && c.height >= 2, "all-in-focus: camera {} is {}×{}, expected at least 2×2", c.name,
                c.width, c.height);
  }
  Layout(rig, options.levels);
  pyramids_.resize(images.size());
  ParallelFor(static_cast<int64_t>(images.size()), 1, [&](int64_t begin, int64_t end, int) {
    for (int64_t i = begin; i < end; ++i) {
      CameraPyramid& p = pyramids_[static_cast<size_t>(i)];
      p.bgr.resize(static_cast<size_t>(levels_));
      p.gray.resize(static_cast<size_t>(levels_));
      for (int l = 0; l < levels_; ++l) {
        LevelStore& store = stores_[static_cast<size_t>(l)];
        const SweepImages::Camera& c = store.images.cameras[static_cast<size_t>(i)];
        if (l == 0) {
          p.bgr[0] = cv::Mat(c.height, c.width, CV_8UC3, store.bgr.data() + c.bgr_offset);
          images[static_cast<size_t>(i)].copyTo(p.bgr[0]);
        } else if (c.width != p.bgr[l - 1].cols || c.height != p.bgr[l - 1].rows) {
          cv::pyrDown(p.bgr[l - 1], p.bgr[l]);  // 5-tap [1 4 6 4 1]/16 separable, factor 2
        } else {
          p.bgr[l] = p.bgr[l - 1];
        }
        p.gray[l] = cv::Mat(c.height, c.width, CV_8UC1, store.gray.data() + c.gray_offset);
        cv::cvtColor(p.bgr[l], p.gray[l], cv::COLOR_BGR2GRAY);
        CensusTransform(p.gray[l], options.census_width, options.census_height, store.census.data() + c.census_offset);
      }
    }
  });
}

// ---------------------------------------------------------------------------------- mapping

Eigen::Vector4d DisplayDepthToScene::ScenePoint(const Ray& ray, double depth) const {
  const double t = RayParameterAtZ(ray, depth);
  const Eigen::Vector3d p = world_from_display_ * ray.At(t);
  return {p.x(), p.y(), p.z(), 1.0};
}

Eigen::Vector3d DepthToScene::StraightPoint(const Ray& ray, double depth) const {
  const Eigen::Vector4d x = ScenePoint(ray, depth);
  return x.head<3>() / x.w();
}

double RetargetedDepthToScene::RadialScale(double depth) const {
  const double cz = retarget_.centre().z();
  return (cz - retarget_.PlacedZ(depth)) / (cz - depth);
}

Eigen::Vector3d RetargetedDepthToScene::StraightPoint(const Ray& ray, double depth) const {
  return world_from_placed_ * ray.At(RayParameterAtZ(ray, depth));
}

Eigen::Vector4d RetargetedDepthToScene::ScenePoint(const Ray& ray, double depth) const {
  const Eigen::Vector3d p = world_from_placed_ * retarget_.PlacedFromDisplay(ray.At(RayParameterAtZ(ray, depth)));
  return {p.x(), p.y(), p.z(), 1.0};
}

int NearestCamerasToRay(const std::vector<Eigen::Vector3d>& centres, const Eigen::Vector3d& point,
                        const Eigen::Vector3d& direction, int count, int16_t* cameras, float* weights) {
  const Eigen::Vector3d u = direction.normalized();
  // The count + 1 smallest distances, by insertion (rigs have tens of cameras).
  constexpr int kMax = DepthSweepPlan::kMaxCameras + 1;
  double best[kMax];
  int index[kMax];
  int n = 0;
  const int keep = std::min(count + 1, kMax);
  for (size_t i = 0; i < centres.size(); ++i) {
    const double d = (centres[i] - point).cross(u).norm();
    if (n == keep && d >= best[n - 1]) continue;
    int k = n < keep ? n++ : n - 1;
    while (k > 0 && best[k - 1] > d) {
      best[k] = best[k - 1];
      index[k] = index[k - 1];
      --k;
    }
    best[k] = d;
    index[k] = static_cast<int>(i);
  }
  const int used = std::min(n, count);
  // The first camera left out weighs 0; with no camera left out, the farthest used weighs a
  // fifth of the nearest's.
  const double limit = n > count ? best[count] : best[used - 1] * 1.25 + 1e-9;
  for (int k = 0; k < used; ++k) {
    cameras[k] = static_cast<int16_t>(index[k]);
    weights[k] = static_cast<float>(std::max(0.0, 1.0 - best[k] / std::max(limit, 1e-12)));
  }
  for (int k = used; k < count; ++k) {
    cameras[k] = -1;
    weights[k] = 0.0f;
  }
  return used;
}

// ------------------------------------------------------------------------------------ plan

void PlaneSpacing::CheckFor(double depth_min, double depth_max) const {
  if (!inverse_origin) return;
  LFD_REQUIRE(std::isfinite(*inverse_origin) && *inverse_origin > depth_max && depth_max > depth_min,
              "all-in-focus plane spacing in inverse depth from {}: expected an origin beyond the depth range {} … {}",
              *inverse_origin, depth_min, depth_max);
}

DepthSweepPlan::DepthSweepPlan(const SweepRays& rays, const DepthToScene& mapping, const Rig& rig, double depth_min,
                               double depth_max, const DepthSweepOptions& options, const PlaneSpacing& spacing)
    : mapping_(mapping), rig_(rig), options_(options), width_(rays.width()), height_(rays.height()),
      depth_min_(depth_min), depth_max_(depth_max), spacing_(spacing),
      tables_(options.luminance_weight, options.luminance_lambda, options.census_weight, options.census_lambda) {
  options_.CheckFor(width_, height_);
  LFD_REQUIRE(std::isfinite(depth_min) && std::isfinite(depth_max) && depth_min < depth_max,
              "all-in-focus depth range {} … {}: expected a finite, non-empty range (min < max)", depth_min, depth_max);
  spacing.CheckFor(depth_min, depth_max);
  LFD_REQUIRE(rig.cameras.size() >= 2 && rig.cameras.size() <= 255, "all-in-focus: rig {} has {} camera(s), expected 2 to 255",
              rig.name, rig.cameras.size());
  for (const Camera& c : rig.cameras) {
    Eigen::Matrix<double, 3, 4> rt;
    rt.leftCols<3>() = c.camera_from_world.rotation.toRotationMatrix();
    rt.col(3) = c.camera_from_world.translation;
    projections_.push_back(c.K * rt);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) projections_f_.push_back(static_cast<float>(projections_.back()(r, k)));
    centres_.push_back(c.Centre());
  }

  const bool affine = mapping.AffineInDepth();
  radial_ = !affine && mapping.Radial();
  if (radial_) {
    const Eigen::Vector4d x0(mapping.RadialCentre().x(), mapping.RadialCentre().y(), mapping.RadialCentre().z(), 1.0);
    for (const auto& p : projections_) {
      const Eigen::Vector3d e = p * x0;
      for (int r = 0; r < 3; ++r) centres_f_.push_back(static_cast<float>(e[r]));
    }
  }
  levels_.resize(static_cast<size_t>(options_.levels));
  up_.resize(static_cast<size_t>(options_.levels));
  for (int l = 0; l + 1 < options_.levels; ++l) {
    // Coarse plane k at level l: k·(n − 1)/(c − 1), rounded half up.
    const int64_t n = PlanesAt(l), c = PlanesAt(l + 1);
    for (int64_t k = 0; k < c; ++k) up_[static_cast<size_t>(l)].push_back(static_cast<int>((2 * k * (n - 1) + (c - 1)) / (2 * (c - 1))));
  }
  for (int l = 0; l < options_.levels; ++l) {
    Level& level = levels_[static_cast<size_t>(l)];
    const int step = 1 << l;
    level.width = (width_ + step - 1) / step;
    level.height = (height_ + step - 1) / step;
    const size_t padded = level.size() + kSweepLanes;
    for (auto* v : {&level.origin, &level.direction})
      for (auto& c : *v) c.assign(padded, 0.0f);
    for (auto* v : {&level.camera, &level.weight})
      for (auto& c : *v) c.assign(padded, 0);
    ParallelFor(level.height, 8, [&](int64_t begin, int64_t end, int) {
      for (int64_t j = begin; j < end; ++j) {
        for (int i = 0; i < level.width; ++i) {
          const size_t idx = static_cast<size_t>(j) * level.width + i;
          const double x = std::min((i + 0.5) * step, width_ - 0.5), y = std::min((j + 0.5) * step, height_ - 0.5);
          Ray ray;
          if (!rays.RayAt(x, y, &ray)) continue;  // no ray: zero direction
          Eigen::Vector4d origin(ray.origin.x(), ray.origin.y(), ray.origin.z(), 0.0);
          Eigen::Vector4d direction(ray.direction.x(), ray.direction.y(), ray.direction.z(), 0.0);
          if (affine || radial_) {
            // Straight: keep the scene segment instead (origin: the homogeneous scene point at
            // depth_min, direction: on to depth_max), so a frame's setup is two projections per
            // camera. Radial: the straight ray Q at depth 0 and its step per unit of depth.
            Eigen::Vector4d a, b;
            if (affine) {
              a = mapping_.ScenePoint(ray, depth_min_);
              b = mapping_.ScenePoint(ray, depth_max_);
            } else {
              const Eigen::Vector3d qa = mapping_.StraightPoint(ray, depth_min_), qb = mapping_.StraightPoint(ray, depth_max_);
              a << qa, 1.0;
              b << qb, 1.0;
            }
            LFD_CHECK(a.w() != 0.0 && b.w() != 0.0, "a straight mapping gave a point at infinity");
            const Eigen::Vector3d pa = a.head<3>() / a.w(), pb = b.head<3>() / b.w();
            origin = a;
            direction = b - a;
            if (radial_) {
              const Eigen::Vector3d step = (pb - pa) / (depth_max_ - depth_min_);
              origin << pa - depth_min_ * step, 1.0;
              direction << step, 0.0;
            }
            int16_t cams[kMaxCameras];
            float weights[kMaxCameras];
            Eigen::Vector3d from = pa, along = pb - pa;
            if (radial_) {
              // Along the preimage's tangent where it crosses the screen (or the range's end
              // nearest it): on `layers` squeezed to half its depth, 92.3% of rays within two
              // plane steps, against 93.9% choosing the cameras per candidate
              // (lightfield/AllInFocus.RetargetedSweep…).
              const double z = std::clamp(0.0, depth_min_, depth_max_), dz = (depth_max_ - depth_min_) * 1e-3;
              const Eigen::Vector4d xa = mapping_.ScenePoint(ray, z), xb = mapping_.ScenePoint(ray, z + dz);
              from = xa.head<3>() / xa.w();
              along = xb.head<3>() / xb.w() - from;
            }
            NearestCamerasToRay(centres_, from, along, options_.cameras, cams, weights);
            // Slots in camera order rather than by distance: neighbouring rays then hold the
            // same camera in the same slot, and the kernels load one camera's row for sixteen.
            int order[kMaxCameras];
            for (int k = 0; k < options_.cameras; ++k) order[k] = k;
            std::sort(order, order + options_.cameras, [&](int a, int b) {
              return (cams[a] < 0 ? 1 << 20 : cams[a]) < (cams[b] < 0 ? 1 << 20 : cams[b]);
            });
            for (int k = 0; k < options_.cameras; ++k) {
              const int c = order[k];
              if (cams[c] < 0) continue;
              level.camera[static_cast<size_t>(k)][idx] = static_cast<uint8_t>(cams[c]);
              level.weight[static_cast<size_t>(k)][idx] = static_cast<uint8_t>(std::lround(255.0f * weights[c]));
            }
          }
          for (int c = 0; c < 4; ++c) {
            level.origin[static_cast<size_t>(c)][idx] = static_cast<float>(origin[c]);
            level.direction[static_cast<size_t>(c)][idx] = static_cast<float>(direction[c]);
          }
        }
      }
    });
  }
}

SweepRayBlock DepthSweepPlan::Level::Block(size_t first, int count) const {
  SweepRayBlock b;
  for (int c = 0; c < 4; ++c) {
    b.origin[c] = origin[static_cast<size_t>(c)].data() + first;
    b.step[c] = direction[static_cast<size_t>(c)].data() + first;
  }
  for (int k = 0; k < kMaxCameras; ++k) {
    b.camera[k] = camera[static_cast<size_t>(k)].data() + first;
    b.weight[k] = weight[static_cast<size_t>(k)].data() + first;
  }
  b.count = count;
  return b;
}

double DepthSweepPlan::PlaneDepth(int level, int k) const {
  const int n = PlanesAt(level);
  if (k == 0) return depth_min_;  // exact at both ends
  if (k == n - 1) return depth_max_;
  return DepthAtFraction(static_cast<double>(k) / (n - 1));
}

double DepthSweepPlan::DepthAtFraction(double f) const {
  if (!spacing_.inverse_origin) return depth_min_ + (depth_max_ - depth_min_) * f;
  const double o = *spacing_.inverse_origin;
  const double u0 = 1.0 / (o - depth_min_), u1 = 1.0 / (o - depth_max_);
  return o - 1.0 / (u0 + (u1 - u0) * f);
}

// ------------------------------------------------------------------------------- the sweep

namespace {

constexpr float kNoCost = std::numeric_limits<float>::infinity();
constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();

// The costs of a few given planes of a ray (the final pass's parabola), as a search.
class PlaneList {
 public:
  void Start(const int* planes, float* costs, int n) {
    planes_ = planes;
    costs_ = costs;
    n_ = n;
    i_ = 0;
  }
  int Next() const { return i_ < n_ ? planes_[i_] : -1; }
  void Report(float cost) { costs_[i_++] = cost; }

 private:
  const int* planes_ = nullptr;
  float* costs_ = nullptr;
  int n_ = 0, i_ = 0;
};

}  // namespace

// Cameras and position of one candidate of a curved mapping, re-chosen per depth along the
// scene ray's local direction, by finite differences (thesis 4.5.2); t = 0 gives the point.
void DepthSweepPlan::LoadCurved(const Ray& ray, double depth, int lane, SweepLanes* lanes) const {
  lanes->Clear(lane);
  const double delta = (depth_max_ - depth_min_) * 1e-3;
  const Eigen::Vector4d x0 = mapping_.ScenePoint(ray, depth);
  const Eigen::Vector4d x1 = mapping_.ScenePoint(ray, depth + delta);
  const Eigen::Vector3d p0 = x0.head<3>() / x0.w(), p1 = x1.head<3>() / x1.w();
  int16_t cams[kMaxCameras];
  float weights[kMaxCameras];
  NearestCamerasToRay(centres_, p0, p1 - p0, options_.cameras, cams, weights);
  const float zero[3] = {0.0f, 0.0f, 0.0f};
  for (int k = 0; k < options_.cameras; ++k) {
    if (cams[k] < 0) continue;
    const Eigen::Vector3f a = (projections_[static_cast<size_t>(cams[k])] * x0).cast<float>();
    lanes->Set(lane, k, cams[k], weights[k], a.data(), zero);
  }
}

// Up to sixteen consecutive rays of one row of a level in the kernels' lanes: Run drives one
// search object per lane (RaySearch, PlaneList) and Evaluate one round of WalkLanes or
// RangeLanes; either way each round evaluates every lane's candidate at once.
struct DepthSweepPlan::Group {
  const DepthSweepPlan& plan;
  const Level& level;
  int level_index;
  const SweepImages& images;
  const SweepCostTables& tables;
  const PlaneTables& planes;
  SweepIsa isa = ActiveSweepIsa();
  bool tabulated;           // straight or radial: lanes loaded once per ray
  int first = 0, count = 0;  // rays first … first + count − 1 in lanes 0 … count − 1
  uint32_t searching = 0;    // lanes whose ray is searched
  int64_t evaluated = 0;     // candidates evaluated (lanes × rounds that had one)
  int64_t calls = 0;         // cost kernel calls (rounds)
  SweepLanes lanes;
  SweepLanesLayout layout;

  Group(const DepthSweepPlan& p, int l, const SweepImages& im, const SweepCostTables& t, const PlaneTables& pt)
      : plan(p), level(p.levels_[static_cast<size_t>(l)]), level_index(l), images(im), tables(t), planes(pt),
        tabulated(p.mapping_.AffineInDepth() || p.radial_) {
    lanes.slots = p.options_.cameras;
  }

  // Rays first … first + n − 1 (one row); their lanes are searched once `searching` is set.
  void Load(int first_ray, int n) {
    first = first_ray;
    count = n;
    searching = 0;
    if (tabulated) {
      SweepLoadRays(isa, level.Block(static_cast<size_t>(first), count), lanes.slots, plan.projections_f_.data(), images,
                    &lanes, &layout, plan.radial_ ? plan.centres_f_.data() : nullptr);
    }
  }
  Ray RayOf(int lane) const { return level.RayOf(static_cast<size_t>(first + lane)); }

  // Runs the searching lanes' searches to their end.
  template <typename Search>
  void Run(Search* searches) {
    float cost[kSweepLanes];
    int plane[kSweepLanes];
    if (!tabulated) {
      for (int l = 0; l < kSweepLanes; ++l) lanes.Clear(l);
    }
    for (;;) {
      uint32_t active = 0;
      for (uint32_t m = searching; m; m &= m - 1) {
        const int l = __builtin_ctz(m);
        plane[l] = searches[l].Next();
        if (plane[l] >= 0) active |= 1u << l;
      }
      if (!active) return;
      Evaluate(plane, active, cost);
      for (uint32_t m = active; m; m &= m - 1) {
        const int l = __builtin_ctz(m);
        searches[l].Report(cost[l]);
      }
    }
  }

  // cost[lane] for the lanes in `active` at plane[lane]: one kernel call.
  void Evaluate(const int* plane, uint32_t active, float* cost) {
    for (uint32_t m = active; m; m &= m - 1) {
      const int l = __builtin_ctz(m);
      if (tabulated) {
        lanes.t[l] = planes.t[static_cast<size_t>(plane[l])];
        lanes.s[l] = planes.s[static_cast<size_t>(plane[l])];
      } else {
        plan.LoadCurved(RayOf(l), plan.PlaneDepth(level_index, plane[l]), l, &lanes);
      }
    }
    if (!tabulated) layout.Fill(lanes, images);
    evaluated += __builtin_popcount(active);
    ++calls;
    SweepCosts(isa, lanes, layout, images, tables, active, cost);
  }

  // The colours of the lanes in `which` at display depths z[lane] (level 0).
  void Colours(uint32_t which, const double* z, uint8_t* bgr) {
    if (!tabulated) {
      for (int l = 0; l < kSweepLanes; ++l) lanes.Clear(l);
    }
    for (uint32_t m = which; m; m &= m - 1) {
      const int l = __builtin_ctz(m);
      if (tabulated) {
        plan.CandidateAt(z[l], &lanes.t[l], &lanes.s[l]);
      } else {
        plan.LoadCurved(RayOf(l), z[l], l, &lanes);
      }
    }
    if (!tabulated) layout.Fill(lanes, images);
    std::memset(bgr, 0, 3 * kSweepLanes);
    if (which) SweepColours(isa, lanes, layout, images, which, bgr);
  }
};

void DepthSweepPlan::CandidateAt(double depth, float* t, float* s) const {
  if (radial_) {
    const double sigma = mapping_.RadialScale(depth);
    *t = static_cast<float>(sigma);
    *s = static_cast<float>(sigma * depth);
  } else {
    *t = static_cast<float>((depth - depth_min_) / (depth_max_ - depth_min_));
    *s = 0.0f;
  }
}

DepthSweepPlan::PlaneTables DepthSweepPlan::TablesOf(int level) const {
  PlaneTables p;
  const int n = PlanesAt(level);
  for (int k = 0; k < n; ++k) {
    float t, s;
    if (radial_) {
      CandidateAt(PlaneDepth(level, k), &t, &s);
    } else if (!spacing_.inverse_origin) {
      t = static_cast<float>(k) / static_cast<float>(n - 1);  // exact at both ends
      s = 0.0f;
    } else {
      CandidateAt(PlaneDepth(level, k), &t, &s);
    }
    p.t.push_back(t);
    p.s.push_back(s);
  }
  return p;
}

namespace {

// A walk level's candidates for ray i of a row: the planes (`up`: at this level) of its 2×2
// nearest coarse rays, sorted (rays without a depth left out; equal ones kept); their count.
// `row0`, `row1`: the coarse rows above and below the ray.
inline int WalkCandidates(const int* row0, const int* row1, int coarse_width, const int* up, int i, int* sorted) {
  const int x0 = std::clamp((i - 1) >> 1, 0, coarse_width - 1), x1 = std::min(x0 + 1, coarse_width - 1);
  constexpr int kNone = std::numeric_limits<int>::max();
  int k[4] = {row0[x0], row0[x1], row1[x0], row1[x1]};
  for (int& v : k) v = v < 0 ? kNone : up[v];
  // A sorting network of four.
  auto order = [](int& a, int& b) {
    const int lo = std::min(a, b), hi = std::max(a, b);
    a = lo;
    b = hi;
  };
  order(k[0], k[1]);
  order(k[2], k[3]);
  order(k[0], k[2]);
  order(k[1], k[3]);
  order(k[1], k[2]);
  int n = 0;
  for (const int v : k) {
    if (v != kNone) sorted[n++] = v;
  }
  return n;
}

// A walk level's coarse rows above and below its row j (for WalkCandidates).
inline std::pair<const int*, const int*> WalkRows(const int* coarse, int coarse_width, int coarse_height, int j) {
  const int j0 = std::clamp((j - 1) >> 1, 0, coarse_height - 1), j1 = std::min(j0 + 1, coarse_height - 1);
  return {coarse + static_cast<size_t>(j0) * coarse_width, coarse + static_cast<size_t>(j1) * coarse_width};
}

}  // namespace

void DepthSweepPlan::CoarseDepths::Set(const std::vector<int>& coarse_planes, int w, int h, bool extremes) {
  planes = coarse_planes.data();
  width = w;
  height = h;
  nearest.clear();
  farthest.clear();
  if (!extremes) return;
  // Separable 3×3 minimum and maximum over the rays with a depth (−1: none; INT_MAX stands for
  // it in the minimum).
  constexpr int kNone = std::numeric_limits<int>::max();
  const size_t n = coarse_planes.size();
  std::vector<int> row_min(n), row_max(n);
  for (int y = 0; y < h; ++y) {
    const int* p = planes + static_cast<size_t>(y) * w;
    int* mn = row_min.data() + static_cast<size_t>(y) * w;
    int* mx = row_max.data() + static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      int lo = kNone, hi = -1;
      for (int dx = std::max(0, x - 1); dx <= std::min(w - 1, x + 1); ++dx) {
        lo = std::min(lo, p[dx] < 0 ? kNone : p[dx]);
        hi = std::max(hi, p[dx]);
      }
      mn[x] = lo;
      mx[x] = hi;
    }
  }
  nearest.resize(n);
  farthest.resize(n);
  for (int y = 0; y < h; ++y) {
    const size_t row = static_cast<size_t>(y) * w;
    const size_t above = static_cast<size_t>(std::max(0, y - 1)) * w, below = static_cast<size_t>(std::min(h - 1, y + 1)) * w;
    for (int x = 0; x < w; ++x) {
      const int lo = std::min({row_min[above + x], row_min[row + x], row_min[below + x]});
      nearest[row + x] = lo == kNone ? -1 : lo;
      farthest[row + x] = std::max({row_max[above + x], row_max[row + x], row_max[below + x]});
    }
  }
}

bool DepthSweepPlan::CandidateRanges(int level, int i, int j, const CoarseDepths* coarse, int* lo, int* hi,
                                     int* ranges) const {
  const int n_planes = PlanesAt(level);
  *ranges = 0;
  if (!coarse) {
    lo[0] = 0;
    hi[0] = n_planes - 1;
    *ranges = 1;
    return false;
  }
  const int* up = up_[static_cast<size_t>(level)].data();
  const int coarse_width = coarse->width, coarse_height = coarse->height;
  const bool walk = level < options_.finest_level;
  int c[4], m = 0;
  if (walk) {
    // Below the finest depth level: the depth of one of the 2×2 nearest coarse rays, the one
    // this ray matches best (edge-aware upsampling).
    const auto [row0, row1] = WalkRows(coarse->planes, coarse_width, coarse_height, j);
    m = WalkCandidates(row0, row1, coarse_width, up, i, c);
  } else {
    // The coarse ray's plane and, with edge_candidates, the nearest and farthest plane of its
    // 3×3 neighbourhood: in that order they are sorted (the neighbourhood holds the ray).
    const size_t a = static_cast<size_t>(std::min(j / 2, coarse_height - 1)) * coarse_width +
                     std::min(i / 2, coarse_width - 1);
    const bool edges = !coarse->nearest.empty();
    for (const int k : {edges ? coarse->nearest[a] : -1, coarse->planes[a], edges ? coarse->farthest[a] : -1}) {
      if (k >= 0) c[m++] = up[k];
    }
  }
  if (m == 0) c[m++] = n_planes / 2;  // no coarse depth: around the middle
  const int radius = walk ? 0 : options_.refine_radius;
  for (int k = 0; k < m; ++k) {
    lo[k] = std::max(0, c[k] - radius);
    hi[k] = std::min(n_planes - 1, c[k] + radius);
  }
  *ranges = m;
  return walk;
}

namespace {

// The plane index below a plane step: the vertex of the parabola through a plane's cost and its
// neighbours' (within ±½; 0 where a neighbour is unknown or the plane is no minimum).
double SubPlaneOffset(float below, float centre, float above) {
  const float curvature = below - 2 * centre + above;
  if (!std::isfinite(curvature) || !(curvature > 0) || !(centre <= below) || !(centre <= above)) return 0.0;
  return std::clamp(0.5 * (below - above) / curvature, -0.5, 0.5);
}

}  // namespace

std::vector<float> DepthSweepPlan::SubPlaneIndices(const LevelResult& level) const {
  std::vector<float> k(level.planes.size());
  for (size_t a = 0; a < k.size(); ++a) {
    k[a] = level.planes[a] < 0 ? kUnknown
                               : static_cast<float>(level.planes[a] + SubPlaneOffset(level.neighbours[a][0], level.costs[a],
                                                                                     level.neighbours[a][1]));
  }
  return k;
}

bool DepthSweepPlan::InterpolateSmooth(const LevelResult& coarse, const std::vector<float>& coarse_k, int i, int j,
                                       float* fraction) const {
  const Level& up = levels_[1];
  // The ray's position among level 1's rays (whose centres are at (k + ½)·2 in level 0's units).
  const double x = 0.5 * (i - 0.5), y = 0.5 * (j - 0.5);
  const int xa = static_cast<int>(std::floor(x)), ya = static_cast<int>(std::floor(y));
  const double wx = x - xa, wy = y - ya;
  const int x0 = std::clamp(xa, 0, up.width - 1), x1 = std::clamp(xa + 1, 0, up.width - 1);
  const int y0 = std::clamp(ya, 0, up.height - 1), y1 = std::clamp(ya + 1, 0, up.height - 1);
  const size_t at[4] = {static_cast<size_t>(y0) * up.width + x0, static_cast<size_t>(y0) * up.width + x1,
                        static_cast<size_t>(y1) * up.width + x0, static_cast<size_t>(y1) * up.width + x1};
  int lo = std::numeric_limits<int>::max(), hi = -1;
  for (const size_t a : at) {
    lo = std::min(lo, coarse.planes[a]);
    hi = std::max(hi, coarse.planes[a]);
  }
  if (lo < 0 || hi - lo > 1) return false;  // a ray missing, or an edge: searched
  double k[4];
  for (int q = 0; q < 4; ++q) k[q] = coarse_k[at[q]];
  const double k1 = (1 - wy) * ((1 - wx) * k[0] + wx * k[1]) + wy * ((1 - wx) * k[2] + wx * k[3]);
  *fraction = static_cast<float>(k1 * (PlanesAt(0) - 1) / (PlanesAt(1) - 1));
  return true;
}

bool DepthSweepPlan::TakeInterpolated(const LevelResult& coarse, const std::vector<float>& coarse_k, int i, int j,
                                      LevelResult* out) const {
  const Level& lv = levels_[0];
  const Level& up = levels_[1];
  const size_t idx = static_cast<size_t>(j) * lv.width + i;
  if (!InterpolateSmooth(coarse, coarse_k, i, j, &out->fractions[idx])) return false;
  out->planes[idx] = std::clamp(static_cast<int>(std::lround(out->fractions[idx])), 0, PlanesAt(0) - 1);
  out->costs[idx] = coarse.costs[static_cast<size_t>(std::min(j / 2, up.height - 1)) * up.width + std::min(i / 2, up.width - 1)];
  return true;
}

void DepthSweepPlan::SweepLevel(int level, const CameraPyramids& pyramids, const LevelResult* coarse,
                                LevelResult* out) const {
  const Level& lv = levels_[static_cast<size_t>(level)];
  const Level* upper = coarse ? &levels_[static_cast<size_t>(level + 1)] : nullptr;
  CoarseDepths coarse_depths;
  if (coarse) {
    coarse_depths.Set(coarse->planes, upper->width, upper->height,
                      /*extremes=*/options_.edge_candidates && level >= options_.finest_level);
  }
  const SweepCostTables& tables = tables_;
  const SweepImages& images = pyramids.images(std::min(level, pyramids.levels() - 1));
  const PlaneTables plane_tables = TablesOf(level);
  out->planes.assign(lv.size(), -1);
  out->costs.assign(lv.size(), kNoCost);
  out->neighbours.clear();
  out->margins.clear();
  const bool walk = coarse && level < options_.finest_level;
  // Level 1 keeps its best planes' neighbours for level 0's interpolation.
  const bool keep_neighbours = walk || (level == 1 && options_.smooth_interpolation);
  const bool interpolate = walk && level == 0 && options_.smooth_interpolation && !coarse->neighbours.empty();
  out->fractions.clear();
  if (keep_neighbours) out->neighbours.assign(lv.size(), {kUnknown, kUnknown});
  if (interpolate) out->fractions.assign(lv.size(), kUnknown);
  const std::vector<float> coarse_k = interpolate ? SubPlaneIndices(*coarse) : std::vector<float>();
  if (!coarse) out->margins.assign(lv.size(), kUnknown);
  const bool minima = !coarse && (options_.margins || options_.plain_margin > 0);  // the coarsest level's margins
  std::atomic<int64_t> interpolated{0}, evaluated{0}, calls{0};
  ParallelFor(lv.height, 4, [&](int64_t begin, int64_t end, int) {
    Group group(*this, level, images, tables, plane_tables);
    RaySearch searches[kSweepLanes];
    WalkLanes walks;
    RangeLanes ranges_of;
    // Rounds all lanes take together where the mapping is tabulated: the walk, and searched
    // levels that keep only the best plane.
    const bool walk_lanes = walk && group.tabulated;
    const bool range_lanes = !walk && group.tabulated && !keep_neighbours && !minima;
    int64_t interpolated_here = 0;
    for (int64_t j = begin; j < end; ++j) {
      // A walk takes its candidates straight from its row's two coarse rows (per ray,
      // CandidateRanges' clamps cost level 0 ≈ 6 ms of a node's frame).
      const auto [walk_row0, walk_row1] =
          walk_lanes ? WalkRows(coarse->planes.data(), upper->width, upper->height, static_cast<int>(j))
                     : std::pair<const int*, const int*>{};
      for (int i0 = 0; i0 < lv.width; i0 += kSweepLanes) {
        const int first = static_cast<int>(j) * lv.width + i0, count = std::min(kSweepLanes, lv.width - i0);
        uint32_t searching = 0;
        for (int l = 0; l < count; ++l) {
          const size_t idx = static_cast<size_t>(first + l);
          if (!lv.Valid(idx)) continue;
          if (interpolate && TakeInterpolated(*coarse, coarse_k, i0 + l, static_cast<int>(j), out)) {
            ++interpolated_here;
            continue;
          }
          int lo[4], hi[4], ranges;
          if (walk_lanes) {
            const int n = WalkCandidates(walk_row0, walk_row1, upper->width, up_[static_cast<size_t>(level)].data(),
                                         i0 + l, lo);
            if (n == 0) lo[0] = PlanesAt(level) / 2;  // no coarse depth: the middle, as CandidateRanges
            walks.Set(l, lo, std::max(n, 1));
            searching |= 1u << l;
            continue;
          }
          const bool w =
              CandidateRanges(level, i0 + l, static_cast<int>(j), coarse ? &coarse_depths : nullptr, lo, hi, &ranges);
          if (range_lanes) {
            ranges_of.Set(l, lo, hi, ranges);
          } else {
            searches[l].Start(lo, hi, ranges, PlanesAt(level), w, minima);
          }
          searching |= 1u << l;
        }
        if (!searching) continue;  // every ray interpolated: nothing to load
        group.Load(first, count);
        auto evaluate = [&](const int* plane, uint32_t active, float* cost) { group.Evaluate(plane, active, cost); };
        if (range_lanes) {
          ranges_of.Run(searching, evaluate);
        } else if (walk_lanes) {
          walks.Run(searching, PlanesAt(level), evaluate);
        } else {
          group.searching = searching;
          group.Run(searches);
        }
        for (uint32_t m = searching; m; m &= m - 1) {
          const int l = __builtin_ctz(m);
          const size_t idx = static_cast<size_t>(first + l);
          if (range_lanes) {
            out->planes[idx] = ranges_of.best(l);
            out->costs[idx] = ranges_of.cost(l);
          } else if (walk_lanes) {
            out->planes[idx] = walks.best(l);
            out->costs[idx] = walks.cost(l);
            out->neighbours[idx] = {walks.below(l), walks.above(l)};
          } else {
            out->planes[idx] = searches[l].best();
            out->costs[idx] = searches[l].cost();
            if (keep_neighbours) out->neighbours[idx] = {searches[l].below(), searches[l].above()};
            if (!coarse) out->margins[idx] = searches[l].margin();
          }
        }
      }
    }
    interpolated += interpolated_here;
    evaluated += group.evaluated;
    calls += group.calls;
  });
  out->interpolated = interpolated.load();
  out->work = {evaluated.load(), calls.load()};
  if (options_.median_size > 1) MedianFilter(level, out);
}

// Median filter of the plane indices over the valid rays of each window: cv::medianBlur (SIMD)
// where the window lies inside the level and holds only rays; the exact rule, by hand, at the
// borders and beside rays that miss the screen. Bands of rows in parallel, each with the
// window's half height of rows more on either side (so a band's medians are the whole level's).
void DepthSweepPlan::MedianFilter(int level, LevelResult* result) const {
  const Level& lv = levels_[static_cast<size_t>(level)];
  std::vector<int>* planes = &result->planes;
  std::vector<float>* costs = &result->costs;
  std::vector<std::array<float, 2>>* neighbours = &result->neighbours;
  const int h = options_.median_size / 2;
  std::vector<int> filtered(planes->size());
  const bool simd = PlanesAt(level) <= 256 && lv.width > 2 * h && lv.height > 2 * h;
  const bool moved_costs = !neighbours->empty();
  ParallelFor(lv.height, 32, [&](int64_t begin, int64_t end, int) {
    const int b0 = std::max(0, static_cast<int>(begin) - h), b1 = std::min(lv.height, static_cast<int>(end) + h);
    cv::Mat fast, hand;
    if (simd) {
      cv::Mat index(b1 - b0, lv.width, CV_8U), invalid(b1 - b0, lv.width, CV_8U);
      const int* p = planes->data() + static_cast<size_t>(b0) * lv.width;
      for (size_t k = 0; k < index.total(); ++k) {
        index.data[k] = static_cast<uint8_t>(std::max(0, p[k]));
        invalid.data[k] = p[k] < 0 ? 255 : 0;
      }
      cv::medianBlur(index, fast, options_.median_size);
      cv::dilate(invalid, hand, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * h + 1, 2 * h + 1)));
    }
    int window[49];
    for (int64_t j = begin; j < end; ++j) {
      const bool row_inside = j >= h && j < lv.height - h;
      const uint8_t* fast_row = simd ? fast.ptr<uint8_t>(static_cast<int>(j) - b0) : nullptr;
      const uint8_t* hand_row = simd ? hand.ptr<uint8_t>(static_cast<int>(j) - b0) : nullptr;
      for (int i = 0; i < lv.width; ++i) {
        const size_t idx = static_cast<size_t>(j) * lv.width + i;
        if ((*planes)[idx] < 0) {
          filtered[idx] = -1;
          continue;
        }
        if (simd && row_inside && i >= h && i < lv.width - h && !hand_row[i]) {
          filtered[idx] = fast_row[i];
        } else {
          int n = 0;
          for (int dy = -h; dy <= h; ++dy) {
            const int y = static_cast<int>(j) + dy;
            if (y < 0 || y >= lv.height) continue;
            for (int dx = -h; dx <= h; ++dx) {
              const int x = i + dx;
              if (x < 0 || x >= lv.width) continue;
              const int k = (*planes)[static_cast<size_t>(y) * lv.width + x];
              if (k >= 0) window[n++] = k;
            }
          }
          std::nth_element(window, window + n / 2, window + n);
          filtered[idx] = window[n / 2];
        }
        // The plane ±1 costs a walk level found are for the plane before filtering. A ray the
        // median moved takes the plane itself, without a sub-plane offset: its neighbours'
        // costs are +inf (not evaluated; SubPlaneOffset gives 0) and its cost is the one
        // found where it moved by one plane, NaN (evaluated by the final pass) otherwise.
        // Evaluating the missing costs cost a node's frame ≈ 20 ms (0.48 candidates a ray at
        // level 0) and bought nothing: default's node 9 23.05% bad rays either way.
        if (moved_costs && filtered[idx] != (*planes)[idx]) {
          auto& nb = (*neighbours)[idx];
          const int moved = filtered[idx] - (*planes)[idx];
          (*costs)[idx] = moved == 1 ? nb[1] : moved == -1 ? nb[0] : kUnknown;
          nb = {kNoCost, kNoCost};
        }
      }
    }
  });
  planes->swap(filtered);
}

void DepthSweepPlan::Sweep(const CameraPyramids& pyramids, DepthSweepResult* result, DepthSweepTimings* timings) const {
  LFD_REQUIRE(pyramids.cameras() == static_cast<int>(rig_.cameras.size()),
              "all-in-focus: pyramids of {} cameras for a rig of {}", pyramids.cameras(), rig_.cameras.size());
  LFD_REQUIRE(pyramids.levels() >= 1, "all-in-focus: empty pyramids");
  LevelResult coarse, fine;
  std::vector<float> margins;  // the coarsest level's
  Timer timer;
  for (int l = options_.levels - 1; l >= 0; --l) {
    SweepLevel(l, pyramids, l + 1 < options_.levels ? &coarse : nullptr, &fine);
    if (l == options_.levels - 1) margins.swap(fine.margins);
    std::swap(coarse, fine);
    if (timings) {
      timings->level_s[l] += timer.ElapsedSeconds();
      timings->level_work[l] += coarse.work;
    }
    timer.Restart();
  }
  const SweepWork final_work = FinalPass(pyramids, coarse, margins, result);
  if (timings) {
    timings->final_s += timer.ElapsedSeconds();
    timings->final_work += final_work;
  }
}

SweepWork DepthSweepPlan::FinalPass(const CameraPyramids& pyramids, const LevelResult& level0,
                                    const std::vector<float>& margins, DepthSweepResult* result) const {
  const std::vector<int>& coarse = level0.planes;
  const std::vector<float>& costs = level0.costs;
  const std::vector<std::array<float, 2>>& neighbours = level0.neighbours;
  const Level& top = levels_.back();
  const int shift = options_.levels - 1;
  auto margin_of = [&](int i, int j) {
    return margins[static_cast<size_t>(std::min(j >> shift, top.height - 1)) * top.width + std::min(i >> shift, top.width - 1)];
  };
  const bool plain_fallback = options_.plain_margin > 0 && depth_min_ <= 0.0 && depth_max_ >= 0.0;
  std::atomic<int64_t> plain_rays{0}, evaluated{0}, calls{0};
  // Every element is written below, row by row in parallel (no serial fill first).
  result->depth.create(height_, width_, CV_32F);
  result->cost.create(height_, width_, CV_32F);
  result->margin.create(height_, width_, CV_32F);
  result->colour.create(height_, width_, CV_8UC3);
  // Sub-plane depth: the vertex of the parabola through the costs of the chosen plane and its
  // neighbours (within ±½ plane), so that a surface between two planes is not rounded to one;
  // then the colour there, sixteen rays at a time.
  const SweepCostTables& tables = tables_;
  const SweepImages& images = pyramids.images(0);
  const int planes = PlanesAt(0);
  const PlaneTables plane_tables = TablesOf(0);
  ParallelFor(height_, 8, [&](int64_t begin, int64_t end, int) {
    Group group(*this, 0, images, tables, plane_tables);
    PlaneList lists[kSweepLanes];
    // Per lane: the costs of planes k − 1, k, k + 1 (NaN: not known from the search), and the
    // planes still to evaluate with the entry each fills.
    float c[kSweepLanes][3], found[kSweepLanes][3];
    int missing[kSweepLanes][3], fills[kSweepLanes][3], n_missing[kSweepLanes];
    double z[kSweepLanes];
    alignas(64) uint8_t bgr[3 * kSweepLanes];
    int64_t plain_here = 0;
    for (int64_t j = begin; j < end; ++j) {
      float* depth_row = result->depth.ptr<float>(static_cast<int>(j));
      float* cost_row = result->cost.ptr<float>(static_cast<int>(j));
      float* margin_row = result->margin.ptr<float>(static_cast<int>(j));
      uint8_t* colour_row = result->colour.ptr<uint8_t>(static_cast<int>(j));
      for (int i0 = 0; i0 < width_; i0 += kSweepLanes) {
        group.Load(static_cast<int>(j) * width_ + i0, std::min(kSweepLanes, width_ - i0));
        uint32_t plain = 0;         // lanes that take the screen plane
        uint32_t interpolated = 0;  // lanes whose depth level 0 interpolated
        uint32_t evaluate = 0;      // lanes with costs to find
        for (int l = 0; l < group.count; ++l) {
          const size_t idx = static_cast<size_t>(group.first + l);
          const int i = i0 + l;
          if (coarse[idx] < 0) {  // no ray (the search gives every ray with one a plane)
            depth_row[i] = cost_row[i] = kNoCost;
            margin_row[i] = kUnknown;
            continue;
          }
          const float margin = margin_of(i, static_cast<int>(j));
          margin_row[i] = margin;
          if (plain_fallback && margin < options_.plain_margin) {
            plain |= 1u << l;
            continue;
          }
          if (!level0.fractions.empty() && !std::isnan(level0.fractions[idx])) {
            interpolated |= 1u << l;
            z[l] = DepthAtFraction(std::clamp<double>(level0.fractions[idx], 0.0, planes - 1) / (planes - 1));
            depth_row[i] = static_cast<float>(z[l]);
            // Level 1's cost (unknown where a median moved the plane by more than one).
            cost_row[i] = std::isnan(costs[idx]) ? kNoCost : costs[idx];
            continue;
          }
          group.searching |= 1u << l;
          const int k = coarse[idx];
          for (int d = 0; d < 3; ++d) c[l][d] = neighbours.empty() ? kUnknown : (d == 1 ? costs[idx] : neighbours[idx][d / 2]);
          int& n = n_missing[l];
          n = 0;
          for (int d = 0; d < 3; ++d) {
            if (!std::isnan(c[l][d])) continue;
            const int kk = k + d - 1;
            if (kk < 0 || kk >= planes) {
              c[l][d] = kNoCost;
              continue;
            }
            missing[l][n] = kk;
            fills[l][n++] = d;
          }
          lists[l].Start(missing[l], found[l], n);
          if (n > 0) evaluate |= 1u << l;
        }
        if (evaluate) group.Run(lists);
        for (uint32_t m = group.searching; m; m &= m - 1) {
          const int l = __builtin_ctz(m);
          for (int q = 0; q < n_missing[l]; ++q) c[l][fills[l][q]] = found[l][q];
          const int k = coarse[static_cast<size_t>(group.first + l)];
          z[l] = DepthAtFraction((k + SubPlaneOffset(c[l][0], c[l][1], c[l][2])) / (planes - 1));
          depth_row[i0 + l] = static_cast<float>(z[l]);
          cost_row[i0 + l] = c[l][1];
        }
        for (uint32_t m = plain; m; m &= m - 1) {
          const int l = __builtin_ctz(m);
          z[l] = 0.0;
          depth_row[i0 + l] = 0.0f;
          cost_row[i0 + l] = kUnknown;
        }
        plain_here += __builtin_popcount(plain);
        const uint32_t coloured = group.searching | plain | interpolated;
        group.Colours(coloured, z, bgr);  // black in the other lanes
        std::memcpy(colour_row + 3 * i0, bgr, 3 * static_cast<size_t>(group.count));
      }
    }
    plain_rays += plain_here;
    evaluated += group.evaluated;
    calls += group.calls;
  });
  result->plain_rays = plain_rays.load();
  result->interpolated_rays = level0.interpolated;
  return {evaluated.load(), calls.load()};
}

void DepthSweepPlan::ColourAtDepth(const CameraPyramids& pyramids, const cv::Mat& depth_map, cv::Mat* colour) const {
  LFD_REQUIRE(depth_map.type() == CV_32F && depth_map.cols == width_ && depth_map.rows == height_,
              "all-in-focus: a depth map of {}×{} (type {}) for a batch of {}×{} rays, expected CV_32F",
              depth_map.cols, depth_map.rows, depth_map.type(), width_, height_);
  colour->create(height_, width_, CV_8UC3);
  colour->setTo(cv::Scalar::all(0));
  const SweepCostTables& tables = tables_;
  const SweepImages& images = pyramids.images(0);
  const PlaneTables plane_tables;  // colours only
  ParallelFor(height_, 8, [&](int64_t begin, int64_t end, int) {
    Group group(*this, 0, images, tables, plane_tables);
    double z[kSweepLanes];
    alignas(64) uint8_t bgr[3 * kSweepLanes];
    for (int64_t j = begin; j < end; ++j) {
      const float* depth = depth_map.ptr<float>(static_cast<int>(j));
      for (int i0 = 0; i0 < width_; i0 += kSweepLanes) {
        group.Load(static_cast<int>(j) * width_ + i0, std::min(kSweepLanes, width_ - i0));
        for (int l = 0; l < group.count; ++l) {
          if (!levels_[0].Valid(static_cast<size_t>(group.first + l)) || !std::isfinite(depth[i0 + l])) continue;
          group.searching |= 1u << l;
          z[l] = depth[i0 + l];
        }
        group.Colours(group.searching, z, bgr);
        for (uint32_t m = group.searching; m; m &= m - 1) {
          const int l = __builtin_ctz(m);
          std::memcpy(colour->ptr<uint8_t>(static_cast<int>(j)) + 3 * (i0 + l), bgr + 3 * l, 3);
        }
      }
    }
  });
}

}  // namespace lfd
