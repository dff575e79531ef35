#pragma once
// The depth sweep's inner loops, sixteen rays at a time (issue 27): each lane holds one ray's
// cameras — their homogeneous image positions a + t·b as affine functions of the depth
// fraction t — and one candidate t; a kernel gives every lane's matching cost (the formula in
// depth_sweep.h) or its colour. Vectorising across rays instead of across a ray's four cameras
// keeps every lane busy whatever the camera count.
//
// Three implementations of the same arithmetic in the same order — portable C++, AVX2 (two
// halves of eight lanes) and AVX-512 with VPOPCNTDQ — so they give the same bits; the fastest
// this processor runs is chosen at run time (the build needs no -m flags), and the
// LFD_SWEEP_ISA environment variable (portable, avx2, avx512) or SetSweepIsa picks a slower one.

#include <cstdint>
#include <string_view>
#include <vector>

namespace lfd {

constexpr int kSweepLanes = 16;
constexpr int kSweepMaxCameras = 8;

// One pyramid level of every camera, each kind of image in one allocation, so that a lane
// reaches any camera's texel by a 32-bit offset (one gather for all lanes).
struct SweepImages {
  const uint8_t* gray = nullptr;     // luminance rows, `width` bytes each, cameras one after another
  const uint64_t* census = nullptr;  // census codes, the same layout
  const uint8_t* bgr = nullptr;      // BGR rows, 3·width bytes each (level 0 only; else null)
  struct Camera {
    int32_t gray_offset = 0, census_offset = 0, bgr_offset = 0;  // first texel of the camera
    int32_t width = 0, height = 0;                               // at this level; ≥ 2 each
    float scale = 1.0f;                                          // level-0 pixels → this level's
  };
  std::vector<Camera> cameras;
};
// Bytes past the end of a gray or BGR buffer that a kernel may read (and ignores).
constexpr int kSweepImagePadding = 8;

// Luminance differences from this many grey levels on cost the same: the AVX-512 kernel then
// looks the table up in registers. At the default λ_L = 10, ρ(63) is 0.998 of the most; a
// larger luminance_lambda makes the clamp coarser (ρ(63, 30) = 0.88).
constexpr int kSweepLuminanceSteps = 64;

// Robust cost tables ρ(d, λ)·weight (depth_sweep.h) for integer luminance differences (0 …
// kSweepLuminanceSteps − 1) and Hamming distances (0 … 64).
struct SweepCostTables {
  alignas(64) float luminance[kSweepLuminanceSteps];
  alignas(64) float census[80];  // 0 … 64 used
  SweepCostTables(double luminance_weight, double luminance_lambda, double census_weight, double census_lambda);
};

// Sixteen rays' cameras (structure of arrays, slot-major) and candidates.
struct SweepLanes {
  int slots = 0;  // cameras per ray
  // Per slot and lane: the image position a + t·b + s·c (homogeneous, level-0 pixels; c = 0 for
  // straight rays, where t is the depth fraction), the weight (0: no camera in this slot) and
  // the camera.
  alignas(64) float ax[kSweepMaxCameras][kSweepLanes], ay[kSweepMaxCameras][kSweepLanes],
      az[kSweepMaxCameras][kSweepLanes];
  alignas(64) float bx[kSweepMaxCameras][kSweepLanes], by[kSweepMaxCameras][kSweepLanes],
      bz[kSweepMaxCameras][kSweepLanes];
  alignas(64) float cx[kSweepMaxCameras][kSweepLanes], cy[kSweepMaxCameras][kSweepLanes],
      cz[kSweepMaxCameras][kSweepLanes];
  alignas(64) float weight[kSweepMaxCameras][kSweepLanes];
  alignas(64) int32_t camera[kSweepMaxCameras][kSweepLanes];
  alignas(64) float t[kSweepLanes], s[kSweepLanes];  // each lane's candidate
  // Every c is 0 (no lane radial): the kernels skip the s·c terms (SweepLoadRays without
  // centres sets it; Set with a non-zero c clears it).
  bool straight = true;

  // Lane `lane` with no cameras (its costs are +inf, its colour black).
  void Clear(int lane);
  void Set(int lane, int slot, int camera_index, float w, const float a[3], const float b[3],
           const float c[3] = nullptr);
};

// What a kernel reads besides the lanes: the level's images and, per slot and lane, the
// camera's image layout looked up once per group of rays (SweepLanesLayout::Fill).
struct SweepLanesLayout {
  alignas(64) int32_t gray_offset[kSweepMaxCameras][kSweepLanes], census_offset[kSweepMaxCameras][kSweepLanes],
      bgr_offset[kSweepMaxCameras][kSweepLanes];
  alignas(64) int32_t width[kSweepMaxCameras][kSweepLanes], height[kSweepMaxCameras][kSweepLanes];
  alignas(64) float scale[kSweepMaxCameras][kSweepLanes];
  // From the lanes' camera indices (a lane's unused slots get camera 0's layout: weight 0 hides them).
  void Fill(const SweepLanes& lanes, const SweepImages& images);
};

// Up to sixteen consecutive rays of a sweep plan, stored as structure of arrays: the
// homogeneous scene point at depth fraction 0 and the step on to fraction 1 (origin, step); per
// slot the camera and its weight × 255 (0: no camera). Every array may be read 16 entries on.
struct SweepRayBlock {
  const float* origin[4] = {};
  const float* step[4] = {};
  const uint8_t* camera[kSweepMaxCameras] = {};
  const uint8_t* weight[kSweepMaxCameras] = {};
  int count = 0;  // rays in the block (lanes 0 … count − 1)
};

enum class SweepIsa { kPortable = 0, kAvx2 = 1, kAvx512 = 2 };
std::string_view SweepIsaName(SweepIsa isa);
// The fastest this processor runs.
SweepIsa BestSweepIsa();
// The one in use: BestSweepIsa(), or LFD_SWEEP_ISA's choice, or SetSweepIsa's.
SweepIsa ActiveSweepIsa();
// Uses `isa` from now on (InputError when this processor lacks it); returns the previous one.
SweepIsa SetSweepIsa(SweepIsa isa);

// Lanes 0 … count − 1 from `block` (the others get weight 0): each slot's image position
// a = P·origin, b = P·step, c = 0, P the camera's pixel_from_world (`projections`: 12 floats
// per camera, row-major 3×4), its weight, and where its texels are (`layout`). With `centres`
// (3 floats per camera: P·X₀ of one world point X₀), for rays whose scene point is
// X₀ + σ·(origin + z·step − X₀) (retargeting's radial form, depth_sweep.h): a = P·X₀,
// b = P·origin − a, c = P·step, so that t = σ and s = σ·z give the point.
void SweepLoadRays(SweepIsa isa, const SweepRayBlock& block, int slots, const float* projections,
                   const SweepImages& images, SweepLanes* lanes, SweepLanesLayout* layout,
                   const float* centres = nullptr);

// cost[lane] for the lanes whose bit is set in `active` (others untouched): the weighted
// robust pairwise cost of the cameras that see the lane's candidate at (t, s), +inf with fewer
// than two.
void SweepCosts(SweepIsa isa, const SweepLanes& lanes, const SweepLanesLayout& layout, const SweepImages& images,
                const SweepCostTables& tables, uint32_t active, float* cost);
// bgr[3·lane …] for the active lanes: the weighted mean of the cameras' bilinear BGR samples
// at (t, s) at full resolution (images.bgr), black when none sees the point.
void SweepColours(SweepIsa isa, const SweepLanes& lanes, const SweepLanesLayout& layout, const SweepImages& images,
                  uint32_t active, uint8_t* bgr);

}  // namespace lfd
