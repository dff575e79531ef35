#pragma once
// Coarse-to-fine plane sweeping along rays (thesis 2.7.3 and 4.5.2, after Marton et al.): the
// depth of every ray of a batch — a display module's rendering rays, or a camera's own pixel
// rays — found by matching the cameras nearest to the ray, and the colour seen there.
//
// Per camera and frame: a Gaussian BGR pyramid (5-tap separable, factor 2: cv::pyrDown), its
// luminance and a census pyramid (CameraPyramids, computed once and shared by every batch of
// a frame). Per batch: at the coarsest level every depth plane of that level is tried; each
// finer level doubles the plane count, upsamples the depth and searches `refine_radius` planes
// around it (and around the 3×3 neighbourhood's nearest and farthest depth), then a median
// filter removes speckle. Below `finest_level` a ray only chooses among its 2×2 coarser rays'
// depths and the planes beside the choice; the final depth is refined below a plane step by
// a parabola through the costs. At each candidate depth the scene point comes from one function
// (DepthToScene, which the retargeting issue replaces by its non-linear mapping, thesis
// Algorithm 1), is projected into the `cameras` cameras nearest to the scene ray, and costs
//   Σ_{i<j} w_i·w_j·(α·ρ(|L_i − L_j|, λ_L) + β·ρ(H(c_i, c_j), λ_C)) / Σ_{i<j} w_i·w_j,
// ρ(d, λ) = 1 − exp(−d/λ) — luminance difference L and Hamming distance H of census codes c
// between each pair of those cameras, made robust as in AD-Census (Mei et al. 2011) so that
// one camera that sees an occluder cannot outweigh the others. The colour is the weighted
// mean of those cameras at the chosen depth. w_i falls linearly from 1 at the ray to 0 at the
// first camera left out, so the camera set changes without a seam.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/StdVector>
#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/display/depth_retarget.h"
#include "lfd/geometry/ray.h"
#include "lfd/geometry/rigid3.h"
#include "lfd/lightfield/census.h"
#include "lfd/lightfield/sweep_kernels.h"
#include "lfd/util/json.h"

namespace lfd {

struct DepthSweepOptions {
  // Pyramid levels of the coarse-to-fine sweep; 1 sweeps every plane at full resolution (the
  // brute-force reference).
  int levels = 4;
  // Depth planes at full resolution, evenly spaced over the depth range; level l has
  // planes / 2^l of them (two or more at the coarsest level).
  int planes = 128;
  // The finest level searched: below it, each ray takes the depth of whichever of its 2×2 nearest
  // coarser rays it matches best (edge-aware upsampling), and only the colour is per ray. 0
  // searches at full resolution; 1 costs a quarter and looks the same on the display (the
  // colour barely depends on small depth errors, docs/all-in-focus.md).
  int finest_level = 1;
  // Planes tried on either side of each candidate centre at every finer level. 3: on captures
  // that average each pixel's area, ±2 lost thin structure that the coarse levels miss
  // (bad-ray rate 28.1% against 22.9% on default's node 9, brute force 24.8%), at about the
  // same node time (level 1 costs more, level 0 less).
  int refine_radius = 3;
  // Census window (odd sides, at most 64 bits: width·height − 1 ≤ 64).
  int census_width = 7, census_height = 7;
  // Cost weights α, β and robust scales λ_L (grey levels), λ_C (bits). With λ_C ≈ a third of the
  // census bits and λ_L = 10 (AD-Census' values) the two terms weigh alike on texture; the
  // census term alone decides on gain differences and the luminance term on faint texture.
  // Luminance differences from 64 grey levels on cost the same (kSweepLuminanceSteps).
  double luminance_weight = 1.0, census_weight = 1.0;
  double luminance_lambda = 10.0, census_lambda = 16.0;
  // Median filter of the depth after every level (odd; 1: none).
  int median_size = 5;
  // Also search around the nearest and farthest depth of the coarse 3×3 neighbourhood, so that
  // rays at an occlusion edge, blurred by the coarse level, can take either surface's depth.
  bool edge_candidates = true;
  // Cameras matched and blended per ray: the nearest to the scene ray.
  int cameras = 4;
  // Keep the coarsest level's margins (DepthSweepResult::margin; NaN where not kept): the
  // scene's depth range asks for them, plain_margin > 0 keeps them whatever this says. Off by
  // default: a sweep of every plane at full resolution pays ≈ 2.4 ns a candidate for them.
  bool margins = false;
  // Below the finest searched level, rays whose 2×2 nearest coarse rays lie within one plane of
  // each other take the bilinear interpolation of those rays' sub-plane depths instead of a
  // search of their own: only edges are searched at full resolution (issue 27: "fewer
  // candidates where the coarse level is confident"). A node's frame 318 → 229 ms and the
  // emulated eyes within 0.03 dB, but depth within two plane steps for fewer rays (default's
  // node 9: 34.8% bad rays against 23.0%), so off by default: a choice for live nodes.
  bool smooth_interpolation = false;
  // Rays whose coarsest-level margin is below this take the screen plane (depth 0: plain
  // conversion's sampling) where the range holds it: the costs could not tell their depth
  // (untextured or repetitive content), and a wrong depth far off the screen is worse than
  // plain's. 0: never.
  double plain_margin = 0.0;

  // InputError naming the option when a value is out of range.
  void Check() const;
  // Also that `levels` fits a width × height batch of rays (its coarsest level ≥ 2×2).
  void CheckFor(int width, int height) const;
};

// Options from JSON (keys as the field names; keys neither those nor in `also_allowed`, which
// the caller reads, are refused), errors naming the JSON's source.
DepthSweepOptions DepthSweepOptionsFromJson(const JsonValue& json, DepthSweepOptions defaults,
                                            const std::vector<std::string_view>& also_allowed = {});
nlohmann::json DepthSweepOptionsToJson(const DepthSweepOptions& options);

// One camera's pyramids for one frame. Level 0's BGR and every level's luminance are views
// into CameraPyramids' per-level buffers.
struct CameraPyramid {
  std::vector<cv::Mat> bgr;    // CV_8UC3, level 0 = the camera image
  std::vector<cv::Mat> gray;   // CV_8UC1 luminance of each level
};

// Every camera's pyramids for one frame, computed once (cameras in parallel) and shared by
// every batch of rays of that frame. Each level's luminance and census codes of all cameras lie
// in one buffer each (and level 0's BGR), which the sweep's kernels address by 32-bit offsets.
class CameraPyramids {
 public:
  CameraPyramids() = default;
  CameraPyramids(const CameraPyramids&) = delete;
  CameraPyramids& operator=(const CameraPyramids&) = delete;
  // `images`: one 8-bit BGR image per rig camera, of its size.
  void Build(const Rig& rig, const std::vector<cv::Mat>& images, const DepthSweepOptions& options);
  int cameras() const { return static_cast<int>(pyramids_.size()); }
  int levels() const { return levels_; }
  const CameraPyramid& camera(int i) const { return pyramids_[static_cast<size_t>(i)]; }
  // Level l of every camera (a camera smaller than the pyramid keeps its last level).
  const SweepImages& images(int level) const { return stores_[static_cast<size_t>(level)].images; }

 private:
  struct LevelStore {
    std::vector<uint8_t> gray, bgr;
    std::vector<uint64_t> census;
    SweepImages images;
  };
  // Sizes and offsets of every level (kept while the rig's image sizes stay the same).
  void Layout(const Rig& rig, int levels);
  int levels_ = 0;
  std::vector<CameraPyramid> pyramids_;
  std::vector<LevelStore> stores_;
  std::vector<std::pair<int, int>> layout_of_;  // the camera sizes the layout was made for
};

// The depth → scene mapping: the scene point (homogeneous, rig world frame) that a ray shows
// at depth value `depth`. The display's is linear (DisplayDepthToScene); retargeting
// substitutes its non-linear one.
class DepthToScene {
 public:
  virtual ~DepthToScene() = default;
  virtual Eigen::Vector4d ScenePoint(const Ray& ray, double depth) const = 0;
  // True when the homogeneous point is affine in depth for every ray: the scene ray is then
  // straight, its nearest cameras are the same at every depth and the sweep picks them once.
  virtual bool AffineInDepth() const { return false; }
  // True for mappings of the radial form X(ray, z) = X₀ + σ(z)·(Q(ray, z) − X₀): Q a straight
  // world ray, affine in z (StraightPoint), X₀ one world point (RadialCentre) and σ a function
  // of the depth alone (RadialScale). Retargeting is one (thesis 4.4: points move along lines
  // through the central observer). The sweep then projects X₀ and Q once per ray and camera,
  // tabulates σ per plane, and chooses a ray's cameras once, along the curve's tangent at the
  // screen for the function it was planned with (later functions keep that choice).
  virtual bool Radial() const { return false; }
  virtual Eigen::Vector3d RadialCentre() const { return Eigen::Vector3d::Zero(); }
  virtual double RadialScale(double /*depth*/) const { return 1.0; }
  virtual Eigen::Vector3d StraightPoint(const Ray& ray, double depth) const;
};

// Display rays and display-space z (mm) as depth; world_from_display places the capture.
class DisplayDepthToScene : public DepthToScene {
 public:
  explicit DisplayDepthToScene(const Sim3d& world_from_display) : world_from_display_(world_from_display) {}
  Eigen::Vector4d ScenePoint(const Ray& ray, double depth) const override;
  bool AffineInDepth() const override { return true; }

 private:
  Sim3d world_from_display_;
};

// Depth retargeting (thesis Algorithm 1): the depth is display z after retargeting; the
// candidate's display point goes back to the placed frame through the inverse retargeting
// (display/depth_retarget.h) and on to the world. Curved, but radial (Radial()): the sweep
// chooses a ray's cameras once, along the curve's tangent at the screen.
class RetargetedDepthToScene : public DepthToScene {
 public:
  RetargetedDepthToScene(const Sim3d& world_from_placed, const DepthRetarget& retarget)
      : world_from_placed_(world_from_placed), retarget_(retarget) {}
  Eigen::Vector4d ScenePoint(const Ray& ray, double depth) const override;
  bool Radial() const override { return true; }
  Eigen::Vector3d RadialCentre() const override { return world_from_placed_ * retarget_.centre(); }
  // (C_z − f⁻¹(z))/(C_z − z): display depth z back to the placed frame along the line to C.
  double RadialScale(double depth) const override;
  Eigen::Vector3d StraightPoint(const Ray& ray, double depth) const override;
  // Another function for the same placement (a video's next frame): plans stay valid.
  void SetRetarget(const DepthRetarget& retarget) { retarget_ = retarget; }
  const DepthRetarget& retarget() const { return retarget_; }

 private:
  Sim3d world_from_placed_;
  DepthRetarget retarget_;
};

// A batch of rays on a grid: level 0 has width × height rays; level l has
// ceil(width/2^l) × ceil(height/2^l), ray (i, j) through the level-0 position
// ((i + ½)·2^l, (j + ½)·2^l) (clamped to the grid).
class SweepRays {
 public:
  virtual ~SweepRays() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // The ray through level-0 position (x, y); false when there is none (the light misses the
  // screen).
  virtual bool RayAt(double x, double y, Ray* ray) const = 0;
};

// Where a sweep's time goes (seconds, summed over calls): each level's search (level 0 the
// finest), and the last pass (sub-plane depth and colour).
// Work of a sweep's step: candidates (ray × depth) evaluated, and the cost kernel's calls
// (sixteen lanes each: candidates / (16 · calls) is how full the lanes were).
struct SweepWork {
  int64_t candidates = 0, kernel_calls = 0;
  SweepWork& operator+=(const SweepWork& w) {
    candidates += w.candidates;
    kernel_calls += w.kernel_calls;
    return *this;
  }
};

struct DepthSweepTimings {
  double level_s[12] = {};
  double final_s = 0.0;
  SweepWork level_work[12];  // each level's search
  SweepWork final_work;      // the last pass's
};

struct DepthSweepResult {
  cv::Mat colour;  // CV_8UC3, width × height (black where there is no ray)
  cv::Mat depth;   // CV_32F depth value of every ray (+inf where there is no ray)
  cv::Mat cost;    // CV_32F matching cost of the chosen plane (0…α+β; +inf where no camera pair sees it, NaN
                   // where the ray took the screen plane for want of margin)
  // CV_32F margin of the coarsest level's search (RaySearch::margin: how much more the second
  // minimum costs; +inf for one clear minimum, NaN where there is no ray or margins are not kept:
  // DepthSweepOptions::margins).
  cv::Mat margin;
  int64_t plain_rays = 0;  // rays given the screen plane for want of margin (DepthSweepOptions::plain_margin)
  int64_t interpolated_rays = 0;  // rays whose depth level 0 interpolated (DepthSweepOptions::smooth_interpolation)
};

// How a sweep's planes are spaced over its depth range: evenly in the depth value (the
// default; right where the depth value already is a disparity), or evenly in 1/(origin −
// depth), the disparity of cameras standing at depth `origin` and looking towards lower depths
// (display z, cameras on the observer line): near planes closer together, far ones farther
// apart, each step about the same shift in the cameras' images, so that a deep range costs no
// more planes than the cameras can tell apart.
struct PlaneSpacing {
  std::optional<double> inverse_origin;
  // InputError unless the origin lies beyond `depth_max`.
  void CheckFor(double depth_min, double depth_max) const;
};

// The static part of a sweep: the rays of every level and, for straight scene rays, their
// cameras and weights. Built once per batch (a module), reused every frame.
class DepthSweepPlan {
 public:
  DepthSweepPlan(const SweepRays& rays, const DepthToScene& mapping, const Rig& rig, double depth_min,
                 double depth_max, const DepthSweepOptions& options, const PlaneSpacing& spacing = {});
  // Sweeps one frame's pyramids (built with the same options' census window and enough levels):
  // the depth of every ray, then its colour there.
  void Sweep(const CameraPyramids& pyramids, DepthSweepResult* result, DepthSweepTimings* timings = nullptr) const;
  // The colour step alone, at given depths (CV_32F, width × height; non-finite values and
  // rays without cameras give black): e.g. at the ray tracer's true depth, the best colour
  // the cameras can give.
  void ColourAtDepth(const CameraPyramids& pyramids, const cv::Mat& depth, cv::Mat* colour) const;

  int width() const { return width_; }
  int height() const { return height_; }
  double depth_min() const { return depth_min_; }
  double depth_max() const { return depth_max_; }
  // Depth value of plane k of level l (planes >> l planes over the range).
  double PlaneDepth(int level, int k) const;
  // Depth value at fraction f of the range's planes (0: depth_min, 1: depth_max; between
  // planes in the spacing's own measure).
  double DepthAtFraction(double f) const;
  const PlaneSpacing& spacing() const { return spacing_; }
  int PlanesAt(int level) const { return options_.planes >> level; }
  const DepthSweepOptions& options() const { return options_; }

  static constexpr int kMaxCameras = kSweepMaxCameras;

 private:
  // 48 bytes per ray: a 4-module node plans 2.6 M rays (levels included) in 123 MB.
  struct Level {
    int width = 0, height = 0;
    // Per ray, row-major, structure of arrays (the kernels load sixteen at once; every array
    // holds kSweepLanes entries more than there are rays): the ray (in the mapping's frame,
    // w = 0), or for straight mappings the scene segment it shows — the homogeneous world point
    // at depth_min and the step on to depth_max; the nearest cameras of straight rays and their
    // weights × 255 (weight 0: no camera; a ray that misses the screen has a zero direction).
    std::array<std::vector<float>, 4> origin, direction;
    std::array<std::vector<uint8_t>, kMaxCameras> camera, weight;
    size_t size() const { return static_cast<size_t>(width) * height; }
    bool Valid(size_t i) const {
      return direction[0][i] != 0.0f || direction[1][i] != 0.0f || direction[2][i] != 0.0f || direction[3][i] != 0.0f;
    }
    Ray RayOf(size_t i) const {
      return {Eigen::Vector3d(origin[0][i], origin[1][i], origin[2][i]),
              Eigen::Vector3d(direction[0][i], direction[1][i], direction[2][i])};
    }
    SweepRayBlock Block(size_t first, int count) const;
  };
  struct Group;
  // Per plane of a level, the kernels' candidate (t, s): the depth fraction and 0 for straight
  // mappings; σ(z) and σ(z)·z for radial ones.
  struct PlaneTables {
    std::vector<float> t, s;
  };
  PlaneTables TablesOf(int level) const;
  void CandidateAt(double depth, float* t, float* s) const;
  // One level's search: per ray the plane found (−1: no ray) and its cost; at walk levels
  // (below the finest searched one) the costs of the planes either side; at the coarsest
  // level, where every plane is tried, each ray's margin (RaySearch::margin).
  struct LevelResult {
    std::vector<int> planes;
    std::vector<float> costs;
    std::vector<std::array<float, 2>> neighbours;
    std::vector<float> margins;
    // Level 0 with smooth_interpolation: the plane index (level 0's, below a plane step) of
    // the rays whose depth was interpolated rather than searched; NaN for the others.
    std::vector<float> fractions;
    int64_t interpolated = 0;  // how many of them
    SweepWork work;            // the search's
  };
  // Level 0's depth for ray (i, j) where its 2×2 nearest level-1 rays lie within one plane of
  // each other: their sub-plane depths (`coarse_k`, SubPlaneIndices) interpolated bilinearly
  // (`fraction`, level 0's plane index); false at edges and beside rays without a depth.
  bool InterpolateSmooth(const LevelResult& coarse, const std::vector<float>& coarse_k, int i, int j,
                         float* fraction) const;
  // Level 0's ray (i, j) given its interpolated depth, plane and level 1's cost in `out` where
  // InterpolateSmooth gives one; false otherwise.
  bool TakeInterpolated(const LevelResult& coarse, const std::vector<float>& coarse_k, int i, int j,
                        LevelResult* out) const;
  // Each ray's plane index below a plane step (its parabola; NaN where it has no depth).
  std::vector<float> SubPlaneIndices(const LevelResult& level) const;
  // Level `level` searched around the coarser level's planes (`coarse`; none at the coarsest).
  void SweepLevel(int level, const CameraPyramids& pyramids, const LevelResult* coarse, LevelResult* out) const;
  // The coarser level's planes (−1: no ray) and, for the edge candidates, each coarse ray's
  // nearest and farthest plane over its 3×3 neighbourhood (found once per level: per ray they
  // cost level 1 ≈ 5 ms a node's frame).
  struct CoarseDepths {
    const int* planes = nullptr;
    int width = 0, height = 0;
    std::vector<int> nearest, farthest;
    void Set(const std::vector<int>& coarse_planes, int w, int h, bool extremes);
  };
  // The candidate plane ranges of ray (i, j) of a level (sorted by lo; no coarse level: every
  // plane); false: a walk level.
  bool CandidateRanges(int level, int i, int j, const CoarseDepths* coarse, int* lo, int* hi, int* ranges) const;
  // The median filter of a level's plane indices (and the ±1 costs that moved with them).
  void MedianFilter(int level, LevelResult* result) const;
  // Level 0's sub-plane depth and colour from its search (and the coarsest level's margins);
  // the costs it evaluated.
  SweepWork FinalPass(const CameraPyramids& pyramids, const LevelResult& level0, const std::vector<float>& margins,
                      DepthSweepResult* result) const;
  // Lane `lane` set up for a curved mapping's cameras at depth `depth` (position at t = 0).
  void LoadCurved(const Ray& ray, double depth, int lane, SweepLanes* lanes) const;

  const DepthToScene& mapping_;
  const Rig& rig_;
  DepthSweepOptions options_;
  int width_ = 0, height_ = 0;
  double depth_min_ = 0.0, depth_max_ = 0.0;
  PlaneSpacing spacing_;
  SweepCostTables tables_;  // the options' robust costs, made once
  std::vector<Level> levels_;
  // Per level l below the coarsest: level l + 1's plane indices as level l's (a table: the
  // division it holds cost level 0's candidate ranges a fifth of their time).
  std::vector<std::vector<int>> up_;
  std::vector<Eigen::Matrix<double, 3, 4>> projections_;  // pixel_from_world of each camera (no distortion)
  std::vector<float> projections_f_;  // the same, 12 floats row-major per camera (the kernels' table)
  bool radial_ = false;                // planned in the mapping's radial form: origin/direction are Q's
  std::vector<float> centres_f_;       // radial: the projection of RadialCentre() in each camera
  std::vector<Eigen::Vector3d> centres_;
};

// The nearest `count` cameras to the line through `point` along `direction` (world frame)
// and their weights (1 at the line, falling linearly to 0 at the nearest camera left out).
int NearestCamerasToRay(const std::vector<Eigen::Vector3d>& centres, const Eigen::Vector3d& point,
                        const Eigen::Vector3d& direction, int count, int16_t* cameras, float* weights);


}  // namespace lfd
