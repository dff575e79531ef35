#include "lfd/lightfield/depth_sweep.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#define LFD_SWEEP_SSE2 1
#endif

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
                                        "cameras"};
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
  get_int("cameras", &o.cameras);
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
          {"cameras", o.cameras}};
}

// --------------------------------------------------------------------------------- pyramids

void CameraPyramids::Build(const Rig& rig, const std::vector<cv::Mat>& images, const DepthSweepOptions& options) {
  options.Check();
  LFD_REQUIRE(images.size() == rig.cameras.size(), "all-in-focus: {} camera images for the {} cameras of rig {}",
              images.size(), rig.cameras.size(), rig.name);
  for (size_t i = 0; i < images.size(); ++i) {
    const Camera& c = rig.cameras[i];
    LFD_REQUIRE(images[i].type() == CV_8UC3 && images[i].cols == c.width && images[i].rows == c.height,
                "all-in-focus: camera {}'s image is {}×{} (type {}), expected 8-bit BGR {}×{}", c.name, images[i].cols,
                images[i].rows, images[i].type(), c.width, c.height);
  }
  levels_ = options.levels;
  pyramids_.resize(images.size());
  ParallelFor(static_cast<int64_t>(images.size()), 1, [&](int64_t begin, int64_t end, int) {
    for (int64_t i = begin; i < end; ++i) {
      CameraPyramid& p = pyramids_[static_cast<size_t>(i)];
      p.bgr.resize(static_cast<size_t>(levels_));
      p.gray.resize(static_cast<size_t>(levels_));
      p.census.resize(static_cast<size_t>(levels_));
      images[static_cast<size_t>(i)].copyTo(p.bgr[0]);
      for (int l = 0; l < levels_; ++l) {
        // A camera smaller than the display's pyramid keeps its last level.
        if (l > 0) {
          if (p.bgr[l - 1].cols >= 4 && p.bgr[l - 1].rows >= 4) {
            cv::pyrDown(p.bgr[l - 1], p.bgr[l]);  // 5-tap [1 4 6 4 1]/16 separable, factor 2
          } else {
            p.bgr[l] = p.bgr[l - 1];
          }
        }
        cv::cvtColor(p.bgr[l], p.gray[l], cv::COLOR_BGR2GRAY);
        CensusTransform(p.gray[l], options.census_width, options.census_height, &p.census[l]);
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

DepthSweepPlan::DepthSweepPlan(const SweepRays& rays, const DepthToScene& mapping, const Rig& rig, double depth_min,
                               double depth_max, const DepthSweepOptions& options)
    : mapping_(mapping), rig_(rig), options_(options), width_(rays.width()), height_(rays.height()),
      depth_min_(depth_min), depth_max_(depth_max) {
  options_.CheckFor(width_, height_);
  LFD_REQUIRE(std::isfinite(depth_min) && std::isfinite(depth_max) && depth_min < depth_max,
              "all-in-focus depth range {} … {}: expected a finite, non-empty range (min < max)", depth_min, depth_max);
  LFD_REQUIRE(rig.cameras.size() >= 2 && rig.cameras.size() < PlannedRay::kNone,
              "all-in-focus: rig {} has {} camera(s), expected 2 to {}", rig.name, rig.cameras.size(),
              PlannedRay::kNone - 1);
  for (const Camera& c : rig.cameras) {
    Eigen::Matrix<double, 3, 4> rt;
    rt.leftCols<3>() = c.camera_from_world.rotation.toRotationMatrix();
    rt.col(3) = c.camera_from_world.translation;
    projections_.push_back(c.K * rt);
    projections_f_.push_back(projections_.back().cast<float>());
    centres_.push_back(c.Centre());
  }

  const bool affine = mapping.AffineInDepth();
  levels_.resize(static_cast<size_t>(options_.levels));
  for (int l = 0; l < options_.levels; ++l) {
    Level& level = levels_[static_cast<size_t>(l)];
    const int step = 1 << l;
    level.width = (width_ + step - 1) / step;
    level.height = (height_ + step - 1) / step;
    level.rays.resize(static_cast<size_t>(level.width) * level.height);
    ParallelFor(level.height, 8, [&](int64_t begin, int64_t end, int) {
      for (int64_t j = begin; j < end; ++j) {
        for (int i = 0; i < level.width; ++i) {
          PlannedRay& r = level.rays[static_cast<size_t>(j) * level.width + i];
          const double x = std::min((i + 0.5) * step, width_ - 0.5), y = std::min((j + 0.5) * step, height_ - 0.5);
          Ray ray;
          r.camera.fill(PlannedRay::kNone);
          r.weight.fill(0);
          r.origin.setZero();
          r.direction.setZero();  // no ray
          if (!rays.RayAt(x, y, &ray)) continue;
          r.origin << ray.origin.cast<float>(), 0.0f;
          r.direction << ray.direction.cast<float>(), 0.0f;
          if (!affine) continue;
          // Straight: keep the scene segment instead (origin: the homogeneous scene point at
          // depth_min, direction: on to depth_max), so a frame's setup is two projections per camera.
          const Eigen::Vector4d a = mapping_.ScenePoint(ray, depth_min_), b = mapping_.ScenePoint(ray, depth_max_);
          LFD_CHECK(a.w() != 0.0 && b.w() != 0.0, "a straight mapping gave a point at infinity");
          const Eigen::Vector3d pa = a.head<3>() / a.w(), pb = b.head<3>() / b.w();
          r.origin = a.cast<float>();
          r.direction = (b - a).cast<float>();
          int16_t cams[kMaxCameras];
          float weights[kMaxCameras];
          NearestCamerasToRay(centres_, pa, pb - pa, options_.cameras, cams, weights);
          for (int k = 0; k < options_.cameras; ++k) {
            r.camera[static_cast<size_t>(k)] = cams[k] < 0 ? PlannedRay::kNone : static_cast<uint8_t>(cams[k]);
            r.weight[static_cast<size_t>(k)] = static_cast<uint8_t>(std::lround(255.0f * weights[k]));
          }
        }
      }
    });
  }
}

double DepthSweepPlan::PlaneDepth(int level, int k) const {
  const int n = PlanesAt(level);
  return depth_min_ + (depth_max_ - depth_min_) * k / (n - 1);
}

// ------------------------------------------------------------------------------- the sweep

namespace {

constexpr float kNoCost = std::numeric_limits<float>::infinity();

// One camera as seen along one ray at one level: its homogeneous image position is a + t·b
// for the depth fraction t (straight rays), in level-0 pixels.
struct RayCamera {
  int camera;
  float weight;
  Eigen::Vector3f a, b;
};

struct LevelImages {
  const uint8_t* gray;
  size_t gray_step;
  const uint64_t* census;
  int width, height;
  float scale;  // level-0 pixels → this level's pixels
};

// Robust cost tables ρ(d, λ)·weight for integer luminance differences and Hamming distances.
struct CostTables {
  float luminance[256];
  float census[65];
  explicit CostTables(const DepthSweepOptions& o) {
    for (int d = 0; d < 256; ++d)
      luminance[d] = static_cast<float>(o.luminance_weight * (1.0 - std::exp(-d / o.luminance_lambda)));
    for (int d = 0; d <= 64; ++d)
      census[d] = static_cast<float>(o.census_weight * (1.0 - std::exp(-d / o.census_lambda)));
  }
};

// A camera's sample at one candidate: luminance (bilinear) and census code (nearest texel).
struct Sample {
  float luminance;
  uint64_t code;
  float weight;
};

inline bool SampleAt(const LevelImages& im, float u0, float v0, Sample* s) {
  const float u = u0 * im.scale - 0.5f, v = v0 * im.scale - 0.5f;  // texel coordinates
  if (!(u >= 0.0f && v >= 0.0f && u <= im.width - 1 && v <= im.height - 1)) return false;
  const int x0 = std::min(static_cast<int>(u), im.width - 2 < 0 ? 0 : im.width - 2);
  const int y0 = std::min(static_cast<int>(v), im.height - 2 < 0 ? 0 : im.height - 2);
  const float fx = u - x0, fy = v - y0;
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const uint8_t* r0 = im.gray + im.gray_step * y0;
  const uint8_t* r1 = im.gray + im.gray_step * y1;
  const float top = r0[x0] + fx * (r0[x1] - r0[x0]);
  const float bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
  s->luminance = top + fy * (bottom - top);
  const int cx = std::min(static_cast<int>(u + 0.5f), im.width - 1), cy = std::min(static_cast<int>(v + 0.5f), im.height - 1);
  s->code = im.census[static_cast<size_t>(cy) * im.width + cx];
  return true;
}

// The pairwise robust cost of the samples; kNoCost with fewer than two.
template <bool kPopcnt>
inline float PairCost(const Sample* s, int n, const CostTables& tables) {
  if (n < 2) return kNoCost;
  float sum = 0.0f, norm = 0.0f;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const float w = s[i].weight * s[j].weight;
      const int dl = std::min(255, static_cast<int>(std::abs(s[i].luminance - s[j].luminance) + 0.5f));
      const int dc = Popcount64<kPopcnt>(s[i].code ^ s[j].code);
      sum += w * (tables.luminance[dl] + tables.census[dc]);
      norm += w;
    }
  }
  return norm > 0.0f ? sum / norm : kNoCost;
}

}  // namespace

struct DepthSweepPlan::Worker {
  const DepthSweepPlan& plan;
  const CameraPyramids& pyramids;
  const CostTables& tables;
  int level;
  std::vector<LevelImages> images;  // per camera at this level

  Worker(const DepthSweepPlan& p, const CameraPyramids& pyr, const CostTables& t, int l)
      : plan(p), pyramids(pyr), tables(t), level(l) {
    for (int c = 0; c < pyr.cameras(); ++c) {
      const int cl = std::min(l, pyr.levels() - 1);
      const CameraPyramid& cp = pyr.camera(c);
      const cv::Mat& g = cp.gray[static_cast<size_t>(cl)];
      images.push_back({g.ptr<uint8_t>(0), g.step, cp.census[static_cast<size_t>(cl)].codes.data(), g.cols, g.rows,
                        static_cast<float>(g.cols) / plan.rig_.cameras[static_cast<size_t>(c)].width});
    }
  }

  // The cameras of a straight ray with their image positions as affine functions of the
  // depth fraction.
  int Setup(const PlannedRay& r, RayCamera* rc) const {
    int n = 0;
    for (int k = 0; k < plan.options_.cameras; ++k) {
      if (r.camera[k] == PlannedRay::kNone || r.weight[k] == 0) continue;
      const Eigen::Matrix<float, 3, 4>& p = plan.projections_f_[r.camera[k]];
      const Eigen::Vector3f a = p * r.origin;
      const Eigen::Vector3f b = p * r.direction;
      rc[n++] = {r.camera[k], r.weight[k] / 255.0f, a, b};
    }
    return n;
  }

  // Cameras and positions of one candidate for a curved mapping (re-chosen per depth along
  // the scene ray's local direction, by finite differences: thesis 4.5.2).
  int SetupCurved(const PlannedRay& r, double depth, RayCamera* rc) const {
    const double delta = (plan.depth_max_ - plan.depth_min_) * 1e-3;
    const Ray ray = r.ToRay();
    const Eigen::Vector4d x0 = plan.mapping_.ScenePoint(ray, depth);
    const Eigen::Vector4d x1 = plan.mapping_.ScenePoint(ray, depth + delta);
    const Eigen::Vector3d p0 = x0.head<3>() / x0.w(), p1 = x1.head<3>() / x1.w();
    int16_t cams[kMaxCameras];
    float weights[kMaxCameras];
    NearestCamerasToRay(plan.centres_, p0, p1 - p0, plan.options_.cameras, cams, weights);
    int n = 0;
    for (int k = 0; k < plan.options_.cameras; ++k) {
      if (cams[k] < 0) continue;
      const Eigen::Vector3d a = plan.projections_[static_cast<size_t>(cams[k])] * x0;
      rc[n++] = {cams[k], weights[k], a.cast<float>(), Eigen::Vector3f::Zero()};
    }
    return n;
  }

  template <bool kPopcnt>
  float CostAt(const RayCamera* rc, int n, float t) const {
#ifdef LFD_SWEEP_SSE2
    if (n == 4) {
      float cost;
      if (CostAt4<kPopcnt>(rc, t, &cost)) return cost;
    }
#endif
    Sample s[kMaxCameras];
    int m = 0;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3f p = rc[k].a + t * rc[k].b;
      if (!(p.z() > 0.0f)) continue;
      const float inv = 1.0f / p.z();
      if (SampleAt(images[static_cast<size_t>(rc[k].camera)], p.x() * inv, p.y() * inv, &s[m])) {
        s[m].weight = rc[k].weight;
        ++m;
      }
    }
    return PairCost<kPopcnt>(s, m, tables);
  }

#ifdef LFD_SWEEP_SSE2
  // CostAt for four cameras that all see the candidate, the four at once in SSE2 lanes — the
  // same operations in the same order as SampleAt and PairCost, so the same cost to the bit.
  // False (nothing computed) when one of them does not see it.
  template <bool kPopcnt>
  bool CostAt4(const RayCamera* rc, float t, float* cost) const {
    alignas(16) float lanes[8][4];
    for (int k = 0; k < 4; ++k) {
      const LevelImages& im = images[static_cast<size_t>(rc[k].camera)];
      lanes[0][k] = rc[k].a.x();
      lanes[1][k] = rc[k].a.y();
      lanes[2][k] = rc[k].a.z();
      lanes[3][k] = rc[k].b.x();
      lanes[4][k] = rc[k].b.y();
      lanes[5][k] = rc[k].b.z();
      lanes[6][k] = im.scale;
      lanes[7][k] = static_cast<float>(im.width - 1);
    }
    const __m128 tt = _mm_set1_ps(t);
    const __m128 px = _mm_add_ps(_mm_load_ps(lanes[0]), _mm_mul_ps(tt, _mm_load_ps(lanes[3])));
    const __m128 py = _mm_add_ps(_mm_load_ps(lanes[1]), _mm_mul_ps(tt, _mm_load_ps(lanes[4])));
    const __m128 pz = _mm_add_ps(_mm_load_ps(lanes[2]), _mm_mul_ps(tt, _mm_load_ps(lanes[5])));
    const __m128 zero = _mm_setzero_ps(), half = _mm_set1_ps(0.5f);
    if (_mm_movemask_ps(_mm_cmpgt_ps(pz, zero)) != 15) return false;
    const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), pz);
    const __m128 scale = _mm_load_ps(lanes[6]);
    const __m128 u = _mm_sub_ps(_mm_mul_ps(_mm_mul_ps(px, inv), scale), half);
    const __m128 v = _mm_sub_ps(_mm_mul_ps(_mm_mul_ps(py, inv), scale), half);
    alignas(16) float hm1[4];
    for (int k = 0; k < 4; ++k) hm1[k] = static_cast<float>(images[static_cast<size_t>(rc[k].camera)].height - 1);
    const __m128 inside = _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(u, zero), _mm_cmpge_ps(v, zero)),
                                     _mm_and_ps(_mm_cmple_ps(u, _mm_load_ps(lanes[7])), _mm_cmple_ps(v, _mm_load_ps(hm1))));
    if (_mm_movemask_ps(inside) != 15) return false;
    alignas(16) int xi[4], yi[4], cxi[4], cyi[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(xi), _mm_cvttps_epi32(u));
    _mm_store_si128(reinterpret_cast<__m128i*>(yi), _mm_cvttps_epi32(v));
    _mm_store_si128(reinterpret_cast<__m128i*>(cxi), _mm_cvttps_epi32(_mm_add_ps(u, half)));
    _mm_store_si128(reinterpret_cast<__m128i*>(cyi), _mm_cvttps_epi32(_mm_add_ps(v, half)));
    alignas(16) float x0f[4], y0f[4], t00[4], t01[4], t10[4], t11[4];
    uint64_t code[4];
    for (int k = 0; k < 4; ++k) {
      const LevelImages& im = images[static_cast<size_t>(rc[k].camera)];
      const int x0 = std::min(xi[k], im.width - 2 < 0 ? 0 : im.width - 2);
      const int y0 = std::min(yi[k], im.height - 2 < 0 ? 0 : im.height - 2);
      const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
      const uint8_t* r0 = im.gray + im.gray_step * y0;
      const uint8_t* r1 = im.gray + im.gray_step * y1;
      x0f[k] = static_cast<float>(x0);
      y0f[k] = static_cast<float>(y0);
      t00[k] = r0[x0];
      t01[k] = r0[x1];
      t10[k] = r1[x0];
      t11[k] = r1[x1];
      code[k] = im.census[static_cast<size_t>(std::min(cyi[k], im.height - 1)) * im.width + std::min(cxi[k], im.width - 1)];
    }
    const __m128 fx = _mm_sub_ps(u, _mm_load_ps(x0f)), fy = _mm_sub_ps(v, _mm_load_ps(y0f));
    const __m128 a00 = _mm_load_ps(t00), a10 = _mm_load_ps(t10);
    const __m128 top = _mm_add_ps(a00, _mm_mul_ps(fx, _mm_sub_ps(_mm_load_ps(t01), a00)));
    const __m128 bottom = _mm_add_ps(a10, _mm_mul_ps(fx, _mm_sub_ps(_mm_load_ps(t11), a10)));
    alignas(16) float lum[4];
    _mm_store_ps(lum, _mm_add_ps(top, _mm_mul_ps(fy, _mm_sub_ps(bottom, top))));
    float sum = 0.0f, norm = 0.0f;
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        const float w = rc[i].weight * rc[j].weight;
        const int dl = std::min(255, static_cast<int>(std::abs(lum[i] - lum[j]) + 0.5f));
        const int dc = Popcount64<kPopcnt>(code[i] ^ code[j]);
        sum += w * (tables.luminance[dl] + tables.census[dc]);
        norm += w;
      }
    }
    *cost = norm > 0.0f ? sum / norm : kNoCost;
    return true;
  }
#endif

  // The cost of plane k of this level.
  template <bool kPopcnt>
  float CostOf(const PlannedRay& r, const RayCamera* rc, int n, int k) const {
    if (plan.mapping_.AffineInDepth()) return CostAt<kPopcnt>(rc, n, static_cast<float>(k) / (plan.PlanesAt(level) - 1));
    RayCamera curved[kMaxCameras];
    const int m = SetupCurved(r, plan.PlaneDepth(level, k), curved);
    return CostAt<kPopcnt>(curved, m, 0.0f);
  }

  // The colour of a ray at depth z (level 0): the weighted mean of its cameras' bilinear
  // samples at full resolution; black when none sees the point. `rc`, `n`: from Setup
  // (straight mappings).
  void Colour(const PlannedRay& ray, const RayCamera* straight, int n, double z, uint8_t* out) const {
    RayCamera curved[kMaxCameras];
    const RayCamera* rc = straight;
    float t = static_cast<float>((z - plan.depth_min_) / (plan.depth_max_ - plan.depth_min_));
    if (!plan.mapping_.AffineInDepth()) {
      n = SetupCurved(ray, z, curved);
      rc = curved;
      t = 0.0f;
    }
    float sum[3] = {0, 0, 0}, norm = 0;
    for (int c = 0; c < n; ++c) {
      const Eigen::Vector3f p = rc[c].a + t * rc[c].b;
      if (!(p.z() > 0.0f) || rc[c].weight <= 0.0f) continue;
      const cv::Mat& im = pyramids.camera(rc[c].camera).bgr[0];
      const float u = p.x() / p.z() - 0.5f, v = p.y() / p.z() - 0.5f;
      if (!(u >= 0.0f && v >= 0.0f && u <= im.cols - 1 && v <= im.rows - 1)) continue;
      const int x0 = std::min(static_cast<int>(u), std::max(0, im.cols - 2));
      const int y0 = std::min(static_cast<int>(v), std::max(0, im.rows - 2));
      const int x1 = std::min(x0 + 1, im.cols - 1), y1 = std::min(y0 + 1, im.rows - 1);
      const float fx = u - x0, fy = v - y0;
      const uint8_t* r0 = im.ptr<uint8_t>(y0);
      const uint8_t* r1 = im.ptr<uint8_t>(y1);
      for (int ch = 0; ch < 3; ++ch) {
        const float top = r0[3 * x0 + ch] + fx * (r0[3 * x1 + ch] - r0[3 * x0 + ch]);
        const float bottom = r1[3 * x0 + ch] + fx * (r1[3 * x1 + ch] - r1[3 * x0 + ch]);
        sum[ch] += rc[c].weight * (top + fy * (bottom - top));
      }
      norm += rc[c].weight;
    }
    if (norm > 0.0f) {
      for (int ch = 0; ch < 3; ++ch) out[ch] = static_cast<uint8_t>(std::min(255.0f, sum[ch] / norm + 0.5f));
    }
  }

  // Best plane of one ray among the candidate ranges [lo_i, hi_i] (sorted by lo).
  template <bool kPopcnt>
  void BestPlane(const PlannedRay& r, const RayCamera* rc, int n, const int* lo, const int* hi, int ranges,
                 int* best_plane, float* best_cost) const {
    int best = -1;
    float best_c = kNoCost;
    int done_hi = -1;  // skip planes already tried
    for (int q = 0; q < ranges; ++q) {
      for (int k = std::max(lo[q], done_hi + 1); k <= hi[q]; ++k) {
        const float c = CostOf<kPopcnt>(r, rc, n, k);
        if (c < best_c) {
          best_c = c;
          best = k;
        }
      }
      done_hi = std::max(done_hi, hi[q]);
    }
    // No camera pair sees any candidate: keep the middle candidate, so depth stays finite.
    if (best < 0) best = (lo[0] + hi[0]) / 2;
    *best_plane = best;
    *best_cost = best_c;
  }
};

void DepthSweepPlan::SweepLevel(int level, const CameraPyramids& pyramids, const std::vector<int>* coarse,
                                int coarse_width, int coarse_height, std::vector<int>* planes, std::vector<float>* costs,
                                std::vector<std::array<float, 2>>* neighbours) const {
  const Level& lv = levels_[static_cast<size_t>(level)];
  const CostTables tables(options_);
  const Worker worker(*this, pyramids, tables, level);
  const int n_planes = PlanesAt(level);
  planes->assign(lv.rays.size(), -1);
  costs->assign(lv.rays.size(), kNoCost);
  if (neighbours) neighbours->clear();
  if (neighbours && coarse && level < options_.finest_level) neighbours->assign(lv.rays.size(), {kNoCost, kNoCost});
  const int r = options_.refine_radius;
  const int coarse_planes = coarse ? PlanesAt(level + 1) : 0;
  auto up = [&](int k) {  // a coarse plane index at this level
    return static_cast<int>(std::lround(static_cast<double>(k) * (n_planes - 1) / (coarse_planes - 1)));
  };
  const bool select = coarse && level < options_.finest_level;
  const bool affine = mapping_.AffineInDepth();
  const bool popcnt = HasPopcnt();
  ParallelFor(lv.height, 4, [&](int64_t begin, int64_t end, int) {
    for (int64_t j = begin; j < end; ++j) {
      for (int i = 0; i < lv.width; ++i) {
        const size_t idx = static_cast<size_t>(j) * lv.width + i;
        const PlannedRay& ray = lv.rays[idx];
        if (!ray.valid()) continue;
        int lo[4], hi[4], ranges = 0;
        int c[4], m = 0;
        if (!coarse) {
          lo[0] = 0;
          hi[0] = n_planes - 1;
          ranges = 1;
        } else if (select) {
          // Below the finest depth level: the depth of one of the 2×2 nearest coarse rays, the
          // one this ray matches best (edge-aware upsampling).
          const int i0 = std::clamp((i - 1) >> 1, 0, coarse_width - 1), i1 = std::min(i0 + 1, coarse_width - 1);
          const int jj = static_cast<int>(j);
          const int j0 = std::clamp((jj - 1) >> 1, 0, coarse_height - 1), j1 = std::min(j0 + 1, coarse_height - 1);
          for (const int k : {(*coarse)[static_cast<size_t>(j0) * coarse_width + i0],
                              (*coarse)[static_cast<size_t>(j0) * coarse_width + i1],
                              (*coarse)[static_cast<size_t>(j1) * coarse_width + i0],
                              (*coarse)[static_cast<size_t>(j1) * coarse_width + i1]}) {
            if (k >= 0) c[m++] = up(k);
          }
          if (m == 0) c[m++] = n_planes / 2;
        } else {
          const int ci = std::min(i / 2, coarse_width - 1), cj = std::min(static_cast<int>(j) / 2, coarse_height - 1);
          int centres[3] = {(*coarse)[static_cast<size_t>(cj) * coarse_width + ci], -1, -1};
          if (options_.edge_candidates) {
            int mn = std::numeric_limits<int>::max(), mx = -1;
            for (int dy = -1; dy <= 1; ++dy) {
              for (int dx = -1; dx <= 1; ++dx) {
                const int x = ci + dx, y = cj + dy;
                if (x < 0 || y < 0 || x >= coarse_width || y >= coarse_height) continue;
                const int k = (*coarse)[static_cast<size_t>(y) * coarse_width + x];
                if (k < 0) continue;
                mn = std::min(mn, k);
                mx = std::max(mx, k);
              }
            }
            if (mx >= 0) {
              centres[1] = mn;
              centres[2] = mx;
            }
          }
          for (int k : centres) {
            if (k >= 0) c[m++] = up(k);
          }
          if (m == 0) c[m++] = n_planes / 2;  // the coarse ray had none: search around the middle
        }
        if (coarse) {
          for (int a = 1; a < m; ++a) {  // at most four: insertion sort
            for (int b = a; b > 0 && c[b - 1] > c[b]; --b) std::swap(c[b - 1], c[b]);
          }
          const int radius = select ? 0 : r;
          for (int k = 0; k < m; ++k) {
            lo[ranges] = std::max(0, c[k] - radius);
            hi[ranges] = std::min(n_planes - 1, c[k] + radius);
            ++ranges;
          }
        }
        int best;
        float cost;
        RayCamera rc[kMaxCameras];
        const int cameras = affine ? worker.Setup(ray, rc) : 0;
        auto search = [&](const int* l, const int* h, int n, int* b, float* cst) {
          if (popcnt) {
            worker.BestPlane<true>(ray, rc, cameras, l, h, n, b, cst);
          } else {
            worker.BestPlane<false>(ray, rc, cameras, l, h, n, b, cst);
          }
        };
        search(lo, hi, ranges, &best, &cost);
        if (select) {
          // Then the planes between the coarse ones, on either side of the chosen depth, moving
          // to a neighbour while it is better; its neighbours' costs give the sub-plane depth.
          auto cost_of = [&](int k) {
            if (k < 0 || k >= n_planes) return kNoCost;
            return popcnt ? worker.CostOf<true>(ray, rc, cameras, k) : worker.CostOf<false>(ray, rc, cameras, k);
          };
          float below = cost_of(best - 1), above = cost_of(best + 1);
          for (int moves = 0; moves < 2 && (below < cost || above < cost); ++moves) {
            if (below < above) {
              above = cost;
              cost = below;
              --best;
              below = cost_of(best - 1);
            } else {
              below = cost;
              cost = above;
              ++best;
              above = cost_of(best + 1);
            }
          }
          if (neighbours) (*neighbours)[idx] = {below, above};
        }        (*planes)[idx] = best;
        (*costs)[idx] = cost;
      }
    }
  });
  // Median filter of the plane indices over the valid rays of each window: cv::medianBlur
  // (SIMD) where the window lies inside the level and holds only rays; the exact rule, by
  // hand, at the borders and beside rays that miss the screen.
  if (options_.median_size > 1) {
    const int h = options_.median_size / 2;
    std::vector<int> filtered(planes->size());
    cv::Mat fast, hand;
    if (n_planes <= 256 && lv.width > 2 * h && lv.height > 2 * h) {
      cv::Mat index(lv.height, lv.width, CV_8U), invalid(lv.height, lv.width, CV_8U);
      for (size_t k = 0; k < planes->size(); ++k) {
        index.data[k] = static_cast<uint8_t>(std::max(0, (*planes)[k]));
        invalid.data[k] = (*planes)[k] < 0 ? 255 : 0;
      }
      cv::medianBlur(index, fast, options_.median_size);
      cv::dilate(invalid, hand, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * h + 1, 2 * h + 1)));
    }
    ParallelFor(lv.height, 8, [&](int64_t begin, int64_t end, int) {
      int window[49];
      for (int64_t j = begin; j < end; ++j) {
        const bool row_inside = j >= h && j < lv.height - h;
        for (int i = 0; i < lv.width; ++i) {
          const size_t idx = static_cast<size_t>(j) * lv.width + i;
          if ((*planes)[idx] < 0) {
            filtered[idx] = -1;
            continue;
          }
          if (!fast.empty() && row_inside && i >= h && i < lv.width - h && !hand.data[idx]) {
            filtered[idx] = fast.data[idx];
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
          // The plane ±1 costs a select level found are for the plane before filtering.
          // The plane ±1 costs a select level found are for the plane before filtering: moved by
          // one plane, two of the new plane's three costs are known; NaN marks the ones to find.
          if (neighbours && !neighbours->empty() && filtered[idx] != (*planes)[idx]) {
            constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();
            auto& nb = (*neighbours)[idx];
            const int moved = filtered[idx] - (*planes)[idx];
            const float below = nb[0], centre = (*costs)[idx], above = nb[1];
            if (moved == 1) {
              nb = {centre, kUnknown};
              (*costs)[idx] = above;
            } else if (moved == -1) {
              nb = {kUnknown, centre};
              (*costs)[idx] = below;
            } else {
              nb = {kUnknown, kUnknown};
              (*costs)[idx] = kUnknown;
            }
          }
        }
      }
    });
    planes->swap(filtered);
  }
}

void DepthSweepPlan::Sweep(const CameraPyramids& pyramids, DepthSweepResult* result, DepthSweepTimings* timings) const {
  LFD_REQUIRE(pyramids.cameras() == static_cast<int>(rig_.cameras.size()),
              "all-in-focus: pyramids of {} cameras for a rig of {}", pyramids.cameras(), rig_.cameras.size());
  std::vector<int> coarse, fine;
  std::vector<float> costs;
  std::vector<std::array<float, 2>> neighbours;  // level 0's plane ±1 costs, when its search gave them
  Timer timer;
  for (int l = options_.levels - 1; l >= 0; --l) {
    const Level* upper = l + 1 < options_.levels ? &levels_[static_cast<size_t>(l + 1)] : nullptr;
    SweepLevel(l, pyramids, upper ? &coarse : nullptr, upper ? upper->width : 0, upper ? upper->height : 0, &fine,
               &costs, l == 0 ? &neighbours : nullptr);
    coarse.swap(fine);
    if (timings) timings->level_s[l] += timer.ElapsedSeconds();
    timer.Restart();
  }
  result->depth.create(height_, width_, CV_32F);
  result->cost.create(height_, width_, CV_32F);
  result->colour.create(height_, width_, CV_8UC3);
  // Sub-plane depth: the vertex of the parabola through the costs of the chosen plane and its
  // neighbours (within ±½ plane), so that a surface between two planes is not rounded to one;
  // then the colour there, with the ray's cameras set up once.
  const CostTables tables(options_);
  const Worker worker(*this, pyramids, tables, 0);
  const bool affine = mapping_.AffineInDepth();
  const bool popcnt = HasPopcnt();
  const int planes = PlanesAt(0);
  ParallelFor(height_, 8, [&](int64_t begin, int64_t end, int) {
    for (int64_t j = begin; j < end; ++j) {
      float* depth = result->depth.ptr<float>(static_cast<int>(j));
      float* cost = result->cost.ptr<float>(static_cast<int>(j));
      uint8_t* colour = result->colour.ptr<uint8_t>(static_cast<int>(j));
      for (int i = 0; i < width_; ++i) {
        const size_t idx = static_cast<size_t>(j) * width_ + i;
        const int k = coarse[idx];
        const PlannedRay& ray = levels_[0].rays[idx];
        colour[3 * i] = colour[3 * i + 1] = colour[3 * i + 2] = 0;
        if (!ray.valid() || k < 0) {
          depth[i] = cost[i] = std::numeric_limits<float>::infinity();
          continue;
        }
        RayCamera rc[kMaxCameras];
        const int n = affine ? worker.Setup(ray, rc) : 0;
        constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();
        float c[3] = {kUnknown, kUnknown, kUnknown};
        if (!neighbours.empty()) {
          c[0] = neighbours[idx][0];
          c[1] = costs[idx];
          c[2] = neighbours[idx][1];
        }
        for (int d = -1; d <= 1; ++d) {
          if (!std::isnan(c[d + 1])) continue;  // known from the search
          const int kk = k + d;
          c[d + 1] = kk < 0 || kk >= planes ? kNoCost
                     : popcnt              ? worker.CostOf<true>(ray, rc, n, kk)
                                           : worker.CostOf<false>(ray, rc, n, kk);
        }
        double offset = 0.0;
        const float curvature = c[0] - 2 * c[1] + c[2];
        if (k > 0 && k < planes - 1 && std::isfinite(curvature) && curvature > 0 && c[1] <= c[0] && c[1] <= c[2]) {
          offset = std::clamp(0.5 * (c[0] - c[2]) / curvature, -0.5, 0.5);
        }
        const double z = depth_min_ + (depth_max_ - depth_min_) * (k + offset) / (planes - 1);
        depth[i] = static_cast<float>(z);
        cost[i] = c[1];
        worker.Colour(ray, rc, n, z, colour + 3 * i);
      }
    }
  });
  if (timings) timings->final_s += timer.ElapsedSeconds();
}

void DepthSweepPlan::ColourAtDepth(const CameraPyramids& pyramids, const cv::Mat& depth_map, cv::Mat* colour) const {
  LFD_REQUIRE(depth_map.type() == CV_32F && depth_map.cols == width_ && depth_map.rows == height_,
              "all-in-focus: a depth map of {}×{} (type {}) for a batch of {}×{} rays, expected CV_32F",
              depth_map.cols, depth_map.rows, depth_map.type(), width_, height_);
  const Level& lv = levels_[0];
  colour->create(height_, width_, CV_8UC3);
  const bool affine = mapping_.AffineInDepth();
  const CostTables tables(options_);
  const Worker worker(*this, pyramids, tables, 0);
  ParallelFor(height_, 8, [&](int64_t begin, int64_t end, int) {
    for (int64_t j = begin; j < end; ++j) {
      uint8_t* out = colour->ptr<uint8_t>(static_cast<int>(j));
      const float* depth = depth_map.ptr<float>(static_cast<int>(j));
      for (int i = 0; i < width_; ++i) {
        const PlannedRay& ray = lv.rays[static_cast<size_t>(j) * width_ + i];
        out[3 * i] = out[3 * i + 1] = out[3 * i + 2] = 0;
        if (!ray.valid() || !std::isfinite(depth[i])) continue;
        RayCamera rc[kMaxCameras];
        const int n = affine ? worker.Setup(ray, rc) : 0;
        worker.Colour(ray, rc, n, depth[i], out + 3 * i);
      }
    }
  });
}

}  // namespace lfd
