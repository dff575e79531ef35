#include "lfd/lightfield/sweep_kernels.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <limits>

#if defined(__x86_64__)
#include <immintrin.h>
#define LFD_SWEEP_X86 1
#define LFD_AVX2 __attribute__((target("avx2")))
#define LFD_AVX512 __attribute__((target("avx512f,avx512dq,avx512bw,avx512vl,avx512vpopcntdq")))
#endif

#include "lfd/util/error.h"

// GCC 12's AVX-512 headers start some intrinsics from _mm512_undefined_*(), which its
// uninitialised-use analysis reports at every caller.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace lfd {

namespace {
constexpr float kNoCost = std::numeric_limits<float>::infinity();
}

SweepCostTables::SweepCostTables(double luminance_weight, double luminance_lambda, double census_weight,
                                 double census_lambda) {
  for (int d = 0; d < kSweepLuminanceSteps; ++d) luminance[d] = static_cast<float>(luminance_weight * (1.0 - std::exp(-d / luminance_lambda)));
  for (int d = 0; d < 80; ++d) census[d] = static_cast<float>(census_weight * (1.0 - std::exp(-d / census_lambda)));
}

void SweepLanes::Clear(int lane) {
  for (int s = 0; s < kSweepMaxCameras; ++s) {
    ax[s][lane] = ay[s][lane] = az[s][lane] = bx[s][lane] = by[s][lane] = bz[s][lane] = 0.0f;
    cx[s][lane] = cy[s][lane] = cz[s][lane] = 0.0f;
    weight[s][lane] = 0.0f;
    camera[s][lane] = 0;
  }
  t[lane] = this->s[lane] = 0.0f;
}

void SweepLanes::Set(int lane, int slot, int camera_index, float w, const float a[3], const float b[3],
                     const float c[3]) {
  ax[slot][lane] = a[0];
  ay[slot][lane] = a[1];
  az[slot][lane] = a[2];
  bx[slot][lane] = b[0];
  by[slot][lane] = b[1];
  bz[slot][lane] = b[2];
  if (c && (c[0] != 0.0f || c[1] != 0.0f || c[2] != 0.0f)) straight = false;
  cx[slot][lane] = c ? c[0] : 0.0f;
  cy[slot][lane] = c ? c[1] : 0.0f;
  cz[slot][lane] = c ? c[2] : 0.0f;
  weight[slot][lane] = w;
  camera[slot][lane] = camera_index;
}

void SweepLanesLayout::Fill(const SweepLanes& lanes, const SweepImages& images) {
  for (int s = 0; s < lanes.slots; ++s) {
    for (int l = 0; l < kSweepLanes; ++l) {
      const SweepImages::Camera& c = images.cameras[static_cast<size_t>(lanes.camera[s][l])];
      gray_offset[s][l] = c.gray_offset;
      census_offset[s][l] = c.census_offset;
      bgr_offset[s][l] = c.bgr_offset;
      width[s][l] = c.width;
      height[s][l] = c.height;
      scale[s][l] = c.scale;
    }
  }
}

// ---------------------------------------------------------------------------- portable

namespace {

// One lane's cost: SampleAt and PairCost of the sweep before issue 27, unchanged.
float CostOfLane(const SweepLanes& L, const SweepLanesLayout& Y, const SweepImages& im, const SweepCostTables& tab,
                 int lane) {
  float lum[kSweepMaxCameras], w[kSweepMaxCameras];
  uint64_t code[kSweepMaxCameras];
  int m = 0;
  const float t = L.t[lane], r = L.s[lane];
  for (int s = 0; s < L.slots; ++s) {
    if (!(L.weight[s][lane] > 0.0f)) continue;
    const float px = L.ax[s][lane] + t * L.bx[s][lane] + r * L.cx[s][lane];
    const float py = L.ay[s][lane] + t * L.by[s][lane] + r * L.cy[s][lane];
    const float pz = L.az[s][lane] + t * L.bz[s][lane] + r * L.cz[s][lane];
    if (!(pz > 0.0f)) continue;
    const float inv = 1.0f / pz;
    const int width = Y.width[s][lane], height = Y.height[s][lane];
    const float u = px * inv * Y.scale[s][lane] - 0.5f, v = py * inv * Y.scale[s][lane] - 0.5f;
    if (!(u >= 0.0f && v >= 0.0f && u <= static_cast<float>(width - 1) && v <= static_cast<float>(height - 1))) continue;
    const int x0 = std::min(static_cast<int>(u), std::max(0, width - 2));
    const int y0 = std::min(static_cast<int>(v), std::max(0, height - 2));
    const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
    const float fx = u - static_cast<float>(x0), fy = v - static_cast<float>(y0);
    const uint8_t* r0 = im.gray + Y.gray_offset[s][lane] + static_cast<size_t>(y0) * width;
    const uint8_t* r1 = im.gray + Y.gray_offset[s][lane] + static_cast<size_t>(y1) * width;
    const float top = static_cast<float>(r0[x0]) + fx * (static_cast<float>(r0[x1]) - static_cast<float>(r0[x0]));
    const float bottom = static_cast<float>(r1[x0]) + fx * (static_cast<float>(r1[x1]) - static_cast<float>(r1[x0]));
    lum[m] = top + fy * (bottom - top);
    const int cx = std::min(static_cast<int>(u + 0.5f), width - 1), cy = std::min(static_cast<int>(v + 0.5f), height - 1);
    code[m] = im.census[Y.census_offset[s][lane] + static_cast<size_t>(cy) * width + cx];
    w[m] = L.weight[s][lane];
    ++m;
  }
  float sum = 0.0f, norm = 0.0f;
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      const float ww = w[i] * w[j];
      const int dl = std::min(kSweepLuminanceSteps - 1, static_cast<int>(std::abs(lum[i] - lum[j]) + 0.5f));
      const int dc = __builtin_popcountll(code[i] ^ code[j]);
      sum += ww * (tab.luminance[dl] + tab.census[dc]);
      norm += ww;
    }
  }
  return norm > 0.0f ? sum / norm : kNoCost;
}

void ColourOfLane(const SweepLanes& L, const SweepLanesLayout& Y, const SweepImages& im, int lane, uint8_t* out) {
  float sum[3] = {0.0f, 0.0f, 0.0f}, norm = 0.0f;
  const float t = L.t[lane], r = L.s[lane];
  for (int s = 0; s < L.slots; ++s) {
    if (!(L.weight[s][lane] > 0.0f)) continue;
    const float px = L.ax[s][lane] + t * L.bx[s][lane] + r * L.cx[s][lane];
    const float py = L.ay[s][lane] + t * L.by[s][lane] + r * L.cy[s][lane];
    const float pz = L.az[s][lane] + t * L.bz[s][lane] + r * L.cz[s][lane];
    if (!(pz > 0.0f)) continue;
    const int width = Y.width[s][lane], height = Y.height[s][lane];
    const float u = px / pz - 0.5f, v = py / pz - 0.5f;
    if (!(u >= 0.0f && v >= 0.0f && u <= static_cast<float>(width - 1) && v <= static_cast<float>(height - 1))) continue;
    const int x0 = std::min(static_cast<int>(u), std::max(0, width - 2));
    const int y0 = std::min(static_cast<int>(v), std::max(0, height - 2));
    const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
    const float fx = u - static_cast<float>(x0), fy = v - static_cast<float>(y0);
    const uint8_t* r0 = im.bgr + Y.bgr_offset[s][lane] + static_cast<size_t>(y0) * width * 3;
    const uint8_t* r1 = im.bgr + Y.bgr_offset[s][lane] + static_cast<size_t>(y1) * width * 3;
    const float wt = L.weight[s][lane];
    for (int ch = 0; ch < 3; ++ch) {
      const float a0 = r0[3 * x0 + ch], a1 = r0[3 * x1 + ch], c0 = r1[3 * x0 + ch], c1 = r1[3 * x1 + ch];
      const float top = a0 + fx * (a1 - a0);
      const float bottom = c0 + fx * (c1 - c0);
      sum[ch] += wt * (top + fy * (bottom - top));
    }
    norm += wt;
  }
  out[0] = out[1] = out[2] = 0;
  if (norm > 0.0f) {
    for (int ch = 0; ch < 3; ++ch) out[ch] = static_cast<uint8_t>(std::min(255.0f, sum[ch] / norm + 0.5f));
  }
}

void LoadRaysPortable(const SweepRayBlock& block, int slots, const float* projections, const SweepImages& images,
                      SweepLanes* lanes, SweepLanesLayout* layout, const float* centres) {
  lanes->slots = slots;
  for (int l = 0; l < kSweepLanes; ++l) {
    for (int s = 0; s < slots; ++s) {
      const int camera = l < block.count ? block.camera[s][l] : 0;
      const float* p = projections + 12 * camera;
      const float o[4] = {block.origin[0][l], block.origin[1][l], block.origin[2][l], block.origin[3][l]};
      const float d[4] = {block.step[0][l], block.step[1][l], block.step[2][l], block.step[3][l]};
      float a[3], b[3];
      for (int r = 0; r < 3; ++r) {
        a[r] = p[4 * r] * o[0] + p[4 * r + 1] * o[1] + p[4 * r + 2] * o[2] + p[4 * r + 3] * o[3];
        b[r] = p[4 * r] * d[0] + p[4 * r + 1] * d[1] + p[4 * r + 2] * d[2] + p[4 * r + 3] * d[3];
      }
      const float w = l < block.count ? static_cast<float>(block.weight[s][l]) / 255.0f : 0.0f;
      if (centres) {
        const float* e = centres + 3 * camera;
        const float from_centre[3] = {a[0] - e[0], a[1] - e[1], a[2] - e[2]};
        lanes->Set(l, s, camera, w, e, from_centre, b);
      } else {
        lanes->Set(l, s, camera, w, a, b);
      }
    }
  }
  layout->Fill(*lanes, images);
}

// ------------------------------------------------------------------------------- AVX2

#ifdef LFD_SWEEP_X86

// Eight lanes from `first`: the same operations as CostOfLane, lane-wise. Masked-off lanes add
// +0 to the sums (which start at +0 and only grow), so a skipped pair changes no bit.
LFD_AVX2 inline __m256i Popcount64Avx2(__m256i x) {
  const __m256i table = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 0, 1, 1, 2, 1, 2, 2, 3, 1, 2,
                                         2, 3, 2, 3, 3, 4);
  const __m256i nibble = _mm256_set1_epi8(0x0f);
  const __m256i lo = _mm256_shuffle_epi8(table, _mm256_and_si256(x, nibble));
  const __m256i hi = _mm256_shuffle_epi8(table, _mm256_and_si256(_mm256_srli_epi16(x, 4), nibble));
  return _mm256_sad_epu8(_mm256_add_epi8(lo, hi), _mm256_setzero_si256());
}

struct Avx2Slot {
  __m256 lum, w, ok;
  __m256i code_lo, code_hi;  // lanes 0–3 and 4–7 as 64-bit codes
};

// Projection, visibility and the image position of slot s for eight lanes; `ok` gets the mask.
LFD_AVX2 inline void PositionAvx2(const SweepLanes& L, const SweepLanesLayout& Y, int s, int first, __m256 t,
                                  bool colour, __m256* u, __m256* v, __m256* ok, __m256i* width, __m256i* height) {
  const __m256 zero = _mm256_setzero_ps(), half = _mm256_set1_ps(0.5f);
  const __m256 w = _mm256_load_ps(&L.weight[s][first]);
  const __m256 r = _mm256_load_ps(&L.s[first]);
  __m256 px = _mm256_add_ps(_mm256_load_ps(&L.ax[s][first]), _mm256_mul_ps(t, _mm256_load_ps(&L.bx[s][first])));
  __m256 py = _mm256_add_ps(_mm256_load_ps(&L.ay[s][first]), _mm256_mul_ps(t, _mm256_load_ps(&L.by[s][first])));
  __m256 pz = _mm256_add_ps(_mm256_load_ps(&L.az[s][first]), _mm256_mul_ps(t, _mm256_load_ps(&L.bz[s][first])));
  if (!L.straight) {  // (for straight lanes s·c adds ±0, which changes no result)
    px = _mm256_add_ps(px, _mm256_mul_ps(r, _mm256_load_ps(&L.cx[s][first])));
    py = _mm256_add_ps(py, _mm256_mul_ps(r, _mm256_load_ps(&L.cy[s][first])));
    pz = _mm256_add_ps(pz, _mm256_mul_ps(r, _mm256_load_ps(&L.cz[s][first])));
  }
  __m256 m = _mm256_and_ps(_mm256_cmp_ps(w, zero, _CMP_GT_OQ), _mm256_cmp_ps(pz, zero, _CMP_GT_OQ));
  if (colour) {
    *u = _mm256_sub_ps(_mm256_div_ps(px, pz), half);
    *v = _mm256_sub_ps(_mm256_div_ps(py, pz), half);
  } else {
    const __m256 inv = _mm256_div_ps(_mm256_set1_ps(1.0f), pz);
    const __m256 scale = _mm256_load_ps(&Y.scale[s][first]);
    *u = _mm256_sub_ps(_mm256_mul_ps(_mm256_mul_ps(px, inv), scale), half);
    *v = _mm256_sub_ps(_mm256_mul_ps(_mm256_mul_ps(py, inv), scale), half);
  }
  *width = _mm256_load_si256(reinterpret_cast<const __m256i*>(&Y.width[s][first]));
  *height = _mm256_load_si256(reinterpret_cast<const __m256i*>(&Y.height[s][first]));
  const __m256i one = _mm256_set1_epi32(1);
  const __m256 wm1 = _mm256_cvtepi32_ps(_mm256_sub_epi32(*width, one));
  const __m256 hm1 = _mm256_cvtepi32_ps(_mm256_sub_epi32(*height, one));
  m = _mm256_and_ps(m, _mm256_and_ps(_mm256_cmp_ps(*u, zero, _CMP_GE_OQ), _mm256_cmp_ps(*v, zero, _CMP_GE_OQ)));
  m = _mm256_and_ps(m, _mm256_and_ps(_mm256_cmp_ps(*u, wm1, _CMP_LE_OQ), _mm256_cmp_ps(*v, hm1, _CMP_LE_OQ)));
  *ok = m;
}

// Texel corners: x0, y0 clamped like the portable code, and x1 − x0, y1 − y0 (0 or 1).
LFD_AVX2 inline void CornersAvx2(__m256 u, __m256 v, __m256i width, __m256i height, __m256i* x0, __m256i* y0,
                                 __m256i* dx, __m256i* dy) {
  const __m256i zero = _mm256_setzero_si256(), one = _mm256_set1_epi32(1), two = _mm256_set1_epi32(2);
  *x0 = _mm256_min_epi32(_mm256_cvttps_epi32(u), _mm256_max_epi32(zero, _mm256_sub_epi32(width, two)));
  *y0 = _mm256_min_epi32(_mm256_cvttps_epi32(v), _mm256_max_epi32(zero, _mm256_sub_epi32(height, two)));
  *dx = _mm256_sub_epi32(_mm256_min_epi32(_mm256_add_epi32(*x0, one), _mm256_sub_epi32(width, one)), *x0);
  *dy = _mm256_sub_epi32(_mm256_min_epi32(_mm256_add_epi32(*y0, one), _mm256_sub_epi32(height, one)), *y0);
}

LFD_AVX2 inline __m256 ByteAvx2(__m256i word, __m256i shift) {
  return _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srlv_epi32(word, shift), _mm256_set1_epi32(0xff)));
}

LFD_AVX2 inline __m256 LerpAvx2(__m256 a, __m256 b, __m256 f) {
  return _mm256_add_ps(a, _mm256_mul_ps(f, _mm256_sub_ps(b, a)));
}

LFD_AVX2 void SampleSlotAvx2(const SweepLanes& L, const SweepLanesLayout& Y, const SweepImages& im, int s, int first,
                             __m256 t, Avx2Slot* out) {
  __m256 u, v, ok;
  __m256i width, height, x0, y0, dx, dy;
  PositionAvx2(L, Y, s, first, t, false, &u, &v, &ok, &width, &height);
  CornersAvx2(u, v, width, height, &x0, &y0, &dx, &dy);
  const __m256 fx = _mm256_sub_ps(u, _mm256_cvtepi32_ps(x0)), fy = _mm256_sub_ps(v, _mm256_cvtepi32_ps(y0));
  const __m256i base = _mm256_load_si256(reinterpret_cast<const __m256i*>(&Y.gray_offset[s][first]));
  const __m256i row0 = _mm256_add_epi32(base, _mm256_add_epi32(_mm256_mullo_epi32(y0, width), x0));
  const __m256i row1 = _mm256_add_epi32(row0, _mm256_mullo_epi32(dy, width));
  const __m256i mask = _mm256_castps_si256(ok), zero = _mm256_setzero_si256();
  const int* gray = reinterpret_cast<const int*>(im.gray);
  const __m256i g0 = _mm256_mask_i32gather_epi32(zero, gray, row0, mask, 1);
  const __m256i g1 = _mm256_mask_i32gather_epi32(zero, gray, row1, mask, 1);
  const __m256i shift = _mm256_slli_epi32(dx, 3);
  const __m256 top = LerpAvx2(ByteAvx2(g0, zero), ByteAvx2(g0, shift), fx);
  const __m256 bottom = LerpAvx2(ByteAvx2(g1, zero), ByteAvx2(g1, shift), fx);
  out->lum = LerpAvx2(top, bottom, fy);
  const __m256i one = _mm256_set1_epi32(1);
  const __m256 half = _mm256_set1_ps(0.5f);
  const __m256i cx = _mm256_min_epi32(_mm256_cvttps_epi32(_mm256_add_ps(u, half)), _mm256_sub_epi32(width, one));
  const __m256i cy = _mm256_min_epi32(_mm256_cvttps_epi32(_mm256_add_ps(v, half)), _mm256_sub_epi32(height, one));
  const __m256i cbase = _mm256_load_si256(reinterpret_cast<const __m256i*>(&Y.census_offset[s][first]));
  const __m256i cidx = _mm256_add_epi32(cbase, _mm256_add_epi32(_mm256_mullo_epi32(cy, width), cx));
  const long long* census = reinterpret_cast<const long long*>(im.census);
  // 64-bit gathers take the mask per 64-bit lane: widen the 32-bit mask.
  const __m256i mask_lo = _mm256_cvtepi32_epi64(_mm256_castsi256_si128(mask));
  const __m256i mask_hi = _mm256_cvtepi32_epi64(_mm256_extracti128_si256(mask, 1));
  out->code_lo = _mm256_mask_i32gather_epi64(zero, census, _mm256_castsi256_si128(cidx), mask_lo, 8);
  out->code_hi = _mm256_mask_i32gather_epi64(zero, census, _mm256_extracti128_si256(cidx, 1), mask_hi, 8);
  out->w = _mm256_load_ps(&L.weight[s][first]);
  out->ok = ok;
}

LFD_AVX2 __m256 CostsAvx2(const SweepLanes& L, const SweepLanesLayout& Y, const SweepImages& im,
                          const SweepCostTables& tab, int first) {
  Avx2Slot slot[kSweepMaxCameras];
  const __m256 t = _mm256_load_ps(&L.t[first]);
  for (int s = 0; s < L.slots; ++s) SampleSlotAvx2(L, Y, im, s, first, t, &slot[s]);
  __m256 sum = _mm256_setzero_ps(), norm = _mm256_setzero_ps();
  const __m256 sign = _mm256_set1_ps(-0.0f), half = _mm256_set1_ps(0.5f);
  const __m256i max_dl = _mm256_set1_epi32(kSweepLuminanceSteps - 1);
  const __m256i pack = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
  for (int i = 0; i < L.slots; ++i) {
    for (int j = i + 1; j < L.slots; ++j) {
      const __m256 pair = _mm256_and_ps(slot[i].ok, slot[j].ok);
      const __m256 ww = _mm256_mul_ps(slot[i].w, slot[j].w);
      const __m256 diff = _mm256_andnot_ps(sign, _mm256_sub_ps(slot[i].lum, slot[j].lum));
      const __m256i dl = _mm256_min_epi32(max_dl, _mm256_cvttps_epi32(_mm256_add_ps(diff, half)));
      const __m256 lt = _mm256_mask_i32gather_ps(_mm256_setzero_ps(), tab.luminance, dl, pair, 4);
      // Counts of lanes 0–3 and 4–7 (64-bit) → eight 32-bit lanes.
      const __m256i c_lo = _mm256_permutevar8x32_epi32(Popcount64Avx2(_mm256_xor_si256(slot[i].code_lo, slot[j].code_lo)), pack);
      const __m256i c_hi = _mm256_permutevar8x32_epi32(Popcount64Avx2(_mm256_xor_si256(slot[i].code_hi, slot[j].code_hi)), pack);
      const __m256i dc = _mm256_permute2x128_si256(c_lo, c_hi, 0x20);
      const __m256 ct = _mm256_mask_i32gather_ps(_mm256_setzero_ps(), tab.census, dc, pair, 4);
      sum = _mm256_add_ps(sum, _mm256_and_ps(pair, _mm256_mul_ps(ww, _mm256_add_ps(lt, ct))));
      norm = _mm256_add_ps(norm, _mm256_and_ps(pair, ww));
    }
  }
  const __m256 has = _mm256_cmp_ps(norm, _mm256_setzero_ps(), _CMP_GT_OQ);
  return _mm256_blendv_ps(_mm256_set1_ps(kNoCost), _mm256_div_ps(sum, norm), has);
}

LFD_AVX2 void SweepCostsAvx2(const SweepLanes& L, const SweepLanesLayout& Y, const SweepImages& im,
                             const SweepCostTables& tab, uint32_t active, float* cost) {
  for (int first = 0; first < kSweepLanes; first += 8) {
    const uint32_t bits = (active >> first) & 0xff;
    if (!bits) continue;
    alignas(32) float c[8];
    _mm256_store_ps(c, CostsAvx2(L, Y, im, tab, first));
    for (int k = 0; k < 8; ++k) {
      if (bits >> k & 1) cost[first + k] = c[k];
    }
  }
}

LFD_AVX2 void SweepColoursAvx2(const SweepLanes& L, const SweepLanesLayout& Y, const SweepImages& im, uint32_t active,
                               uint8_t* bgr) {
  for (int first = 0; first < kSweepLanes; first += 8) {
    const uint32_t bits = (active >> first) & 0xff;
    if (!bits) continue;
    const __m256 t = _mm256_load_ps(&L.t[first]);
    __m256 sum[3] = {_mm256_setzero_ps(), _mm256_setzero_ps(), _mm256_setzero_ps()}, norm = _mm256_setzero_ps();
    for (int s = 0; s < L.slots; ++s) {
      __m256 u, v, ok;
      __m256i width, height, x0, y0, dx, dy;
      PositionAvx2(L, Y, s, first, t, true, &u, &v, &ok, &width, &height);
      CornersAvx2(u, v, width, height, &x0, &y0, &dx, &dy);
      const __m256 fx = _mm256_sub_ps(u, _mm256_cvtepi32_ps(x0)), fy = _mm256_sub_ps(v, _mm256_cvtepi32_ps(y0));
      const __m256i three = _mm256_set1_epi32(3);
      const __m256i row_bytes = _mm256_mullo_epi32(width, three);
      const __m256i base = _mm256_load_si256(reinterpret_cast<const __m256i*>(&Y.bgr_offset[s][first]));
      const __m256i a0 = _mm256_add_epi32(base, _mm256_add_epi32(_mm256_mullo_epi32(y0, row_bytes), _mm256_mullo_epi32(x0, three)));
      const __m256i a1 = _mm256_add_epi32(a0, _mm256_mullo_epi32(dx, three));
      const __m256i c0 = _mm256_add_epi32(a0, _mm256_mullo_epi32(dy, row_bytes));
      const __m256i c1 = _mm256_add_epi32(c0, _mm256_mullo_epi32(dx, three));
      const __m256i mask = _mm256_castps_si256(ok), zero = _mm256_setzero_si256();
      const int* base_ptr = reinterpret_cast<const int*>(im.bgr);
      const __m256i g00 = _mm256_mask_i32gather_epi32(zero, base_ptr, a0, mask, 1);
      const __m256i g01 = _mm256_mask_i32gather_epi32(zero, base_ptr, a1, mask, 1);
      const __m256i g10 = _mm256_mask_i32gather_epi32(zero, base_ptr, c0, mask, 1);
      const __m256i g11 = _mm256_mask_i32gather_epi32(zero, base_ptr, c1, mask, 1);
      const __m256 wt = _mm256_and_ps(ok, _mm256_load_ps(&L.weight[s][first]));
      for (int ch = 0; ch < 3; ++ch) {
        const __m256i shift = _mm256_set1_epi32(8 * ch);
        const __m256 top = LerpAvx2(ByteAvx2(g00, shift), ByteAvx2(g01, shift), fx);
        const __m256 bottom = LerpAvx2(ByteAvx2(g10, shift), ByteAvx2(g11, shift), fx);
        sum[ch] = _mm256_add_ps(sum[ch], _mm256_and_ps(ok, _mm256_mul_ps(wt, LerpAvx2(top, bottom, fy))));
      }
      norm = _mm256_add_ps(norm, wt);
    }
    const __m256 has = _mm256_cmp_ps(norm, _mm256_setzero_ps(), _CMP_GT_OQ);
    alignas(32) int32_t out[3][8];
    for (int ch = 0; ch < 3; ++ch) {
      const __m256 value = _mm256_min_ps(_mm256_set1_ps(255.0f), _mm256_add_ps(_mm256_div_ps(sum[ch], norm), _mm256_set1_ps(0.5f)));
      _mm256_store_si256(reinterpret_cast<__m256i*>(out[ch]), _mm256_and_si256(_mm256_castps_si256(has), _mm256_cvttps_epi32(value)));
    }
    for (int k = 0; k < 8; ++k) {
      if (!(bits >> k & 1)) continue;
      for (int ch = 0; ch < 3; ++ch) bgr[3 * (first + k) + ch] = static_cast<uint8_t>(out[ch][k]);
    }
  }
}

// The camera table as 32-bit words: SweepImages::Camera is six of them.
static_assert(sizeof(SweepImages::Camera) == 6 * sizeof(int32_t));

LFD_AVX2 void LoadRaysAvx2(const SweepRayBlock& block, int slots, const float* projections, const SweepImages& images,
                           SweepLanes* lanes, SweepLanesLayout* layout, const float* centres) {
  lanes->slots = slots;
  const int* table = reinterpret_cast<const int*>(images.cameras.data());
  for (int first = 0; first < kSweepLanes; first += 8) {
    const __m256i lane = _mm256_add_epi32(_mm256_set1_epi32(first), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    const __m256i in = _mm256_cmpgt_epi32(_mm256_set1_epi32(block.count), lane);
    __m256 o[4], d[4];
    for (int c = 0; c < 4; ++c) {
      o[c] = _mm256_loadu_ps(block.origin[c] + first);
      d[c] = _mm256_loadu_ps(block.step[c] + first);
    }
    for (int s = 0; s < slots; ++s) {
      const __m256i camera = _mm256_and_si256(
          in, _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(block.camera[s] + first))));
      const __m256i weight8 = _mm256_and_si256(
          in, _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(block.weight[s] + first))));
      const __m256 w = _mm256_div_ps(_mm256_cvtepi32_ps(weight8), _mm256_set1_ps(255.0f));
      const int first_camera = block.count > first ? block.camera[s][first] : 0;
      const __m256i same = _mm256_or_si256(_mm256_cmpeq_epi32(camera, _mm256_set1_epi32(first_camera)),
                                           _mm256_xor_si256(in, _mm256_set1_epi32(-1)));
      const bool uniform = _mm256_movemask_epi8(same) == -1;
      const __m256i row = _mm256_mullo_epi32(camera, _mm256_set1_epi32(12));
      float* a_out[3] = {lanes->ax[s], lanes->ay[s], lanes->az[s]};
      float* b_out[3] = {lanes->bx[s], lanes->by[s], lanes->bz[s]};
      for (int r = 0; r < 3; ++r) {
        __m256 p[4];
        for (int c = 0; c < 4; ++c) {
          p[c] = uniform ? _mm256_set1_ps(projections[12 * first_camera + 4 * r + c])
                         : _mm256_i32gather_ps(projections, _mm256_add_epi32(row, _mm256_set1_epi32(4 * r + c)), 4);
        }
        const __m256 a = _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(p[0], o[0]), _mm256_mul_ps(p[1], o[1])),
                                                     _mm256_mul_ps(p[2], o[2])),
                                       _mm256_mul_ps(p[3], o[3]));
        const __m256 b = _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(p[0], d[0]), _mm256_mul_ps(p[1], d[1])),
                                                     _mm256_mul_ps(p[2], d[2])),
                                       _mm256_mul_ps(p[3], d[3]));
        float* c_out[3] = {lanes->cx[s], lanes->cy[s], lanes->cz[s]};
        if (centres) {
          const __m256 e = uniform ? _mm256_set1_ps(centres[3 * first_camera + r])
                                   : _mm256_i32gather_ps(centres, _mm256_add_epi32(_mm256_mullo_epi32(camera, _mm256_set1_epi32(3)),
                                                                                   _mm256_set1_epi32(r)), 4);
          _mm256_store_ps(a_out[r] + first, e);
          _mm256_store_ps(b_out[r] + first, _mm256_sub_ps(a, e));
          _mm256_store_ps(c_out[r] + first, b);
        } else {
          _mm256_store_ps(a_out[r] + first, a);
          _mm256_store_ps(b_out[r] + first, b);
          _mm256_store_ps(c_out[r] + first, _mm256_setzero_ps());
        }
      }
      _mm256_store_ps(lanes->weight[s] + first, w);
      _mm256_store_si256(reinterpret_cast<__m256i*>(lanes->camera[s] + first), camera);
      const __m256i entry = _mm256_mullo_epi32(camera, _mm256_set1_epi32(6));
      int32_t* fields[6] = {layout->gray_offset[s], layout->census_offset[s], layout->bgr_offset[s],
                            layout->width[s],       layout->height[s],        reinterpret_cast<int32_t*>(layout->scale[s])};
      for (int f = 0; f < 6; ++f) {
        _mm256_store_si256(reinterpret_cast<__m256i*>(fields[f] + first),
                           uniform ? _mm256_set1_epi32(table[6 * first_camera + f])
                                   : _mm256_i32gather_epi32(table, _mm256_add_epi32(entry, _mm256_set1_epi32(f)), 4));
      }
    }
  }
}

// ----------------------------------------------------------------------------- AVX-512

struct Avx512Slot {
  __m512 lum, w;
  __mmask16 ok;
  __m512i code_lo, code_hi;  // lanes 0–7 and 8–15
};

LFD_AVX512 inline void PositionAvx512(const SweepLanes& L, const SweepLanesLayout& Y, int s, __m512 t, bool colour,
                                      __m512* u, __m512* v, __mmask16* ok, __m512i* width, __m512i* height) {
  const __m512 zero = _mm512_setzero_ps(), half = _mm512_set1_ps(0.5f);
  const __m512 w = _mm512_load_ps(L.weight[s]);
  const __m512 r = _mm512_load_ps(L.s);
  __m512 px = _mm512_add_ps(_mm512_load_ps(L.ax[s]), _mm512_mul_ps(t, _mm512_load_ps(L.bx[s])));
  __m512 py = _mm512_add_ps(_mm512_load_ps(L.ay[s]), _mm512_mul_ps(t, _mm512_load_ps(L.by[s])));
  __m512 pz = _mm512_add_ps(_mm512_load_ps(L.az[s]), _mm512_mul_ps(t, _mm512_load_ps(L.bz[s])));
  if (!L.straight) {  // (for straight lanes s·c adds ±0, which changes no result)
    px = _mm512_add_ps(px, _mm512_mul_ps(r, _mm512_load_ps(L.cx[s])));
    py = _mm512_add_ps(py, _mm512_mul_ps(r, _mm512_load_ps(L.cy[s])));
    pz = _mm512_add_ps(pz, _mm512_mul_ps(r, _mm512_load_ps(L.cz[s])));
  }
  __mmask16 m = _mm512_cmp_ps_mask(w, zero, _CMP_GT_OQ) & _mm512_cmp_ps_mask(pz, zero, _CMP_GT_OQ);
  if (colour) {
    *u = _mm512_sub_ps(_mm512_div_ps(px, pz), half);
    *v = _mm512_sub_ps(_mm512_div_ps(py, pz), half);
  } else {
    const __m512 inv = _mm512_div_ps(_mm512_set1_ps(1.0f), pz);
    const __m512 scale = _mm512_load_ps(Y.scale[s]);
    *u = _mm512_sub_ps(_mm512_mul_ps(_mm512_mul_ps(px, inv), scale), half);
    *v = _mm512_sub_ps(_mm512_mul_ps(_mm512_mul_ps(py, inv), scale), half);
  }
  *width = _mm512_load_si512(Y.width[s]);
  *height = _mm512_load_si512(Y.height[s]);
  const __m512i one = _mm512_set1_epi32(1);
  const __m512 wm1 = _mm512_cvtepi32_ps(_mm512_sub_epi32(*width, one));
  const __m512 hm1 = _mm512_cvtepi32_ps(_mm512_sub_epi32(*height, one));
  m &= _mm512_cmp_ps_mask(*u, zero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(*v, zero, _CMP_GE_OQ);
  m &= _mm512_cmp_ps_mask(*u, wm1, _CMP_LE_OQ) & _mm512_cmp_ps_mask(*v, hm1, _CMP_LE_OQ);
  *ok = m;
}

LFD_AVX512 inline void CornersAvx512(__m512 u, __m512 v, __m512i width, __m512i height, __m512i* x0, __m512i* y0,
                                     __m512i* dx, __m512i* dy) {
  const __m512i zero = _mm512_setzero_si512(), one = _mm512_set1_epi32(1), two = _mm512_set1_epi32(2);
  *x0 = _mm512_min_epi32(_mm512_cvttps_epi32(u), _mm512_max_epi32(zero, _mm512_sub_epi32(width, two)));
  *y0 = _mm512_min_epi32(_mm512_cvttps_epi32(v), _mm512_max_epi32(zero, _mm512_sub_epi32(height, two)));
  *dx = _mm512_sub_epi32(_mm512_min_epi32(_mm512_add_epi32(*x0, one), _mm512_sub_epi32(width, one)), *x0);
  *dy = _mm512_sub_epi32(_mm512_min_epi32(_mm512_add_epi32(*y0, one), _mm512_sub_epi32(height, one)), *y0);
}

LFD_AVX512 inline __m512 ByteAvx512(__m512i word, __m512i shift) {
  return _mm512_cvtepi32_ps(_mm512_and_si512(_mm512_srlv_epi32(word, shift), _mm512_set1_epi32(0xff)));
}

LFD_AVX512 inline __m512 LerpAvx512(__m512 a, __m512 b, __m512 f) {
  return _mm512_add_ps(a, _mm512_mul_ps(f, _mm512_sub_ps(b, a)));
}

LFD_AVX512 void SampleSlotAvx512(const SweepLanes& L, const SweepLanesLayout& Y, const SweepImages& im, int s,
                                 __m512 t, Avx512Slot* out) {
  __m512 u, v;
  __mmask16 ok;
  __m512i width, height, x0, y0, dx, dy;
  PositionAvx512(L, Y, s, t, false, &u, &v, &ok, &width, &height);
  CornersAvx512(u, v, width, height, &x0, &y0, &dx, &dy);
  const __m512 fx = _mm512_sub_ps(u, _mm512_cvtepi32_ps(x0)), fy = _mm512_sub_ps(v, _mm512_cvtepi32_ps(y0));
  const __m512i row0 = _mm512_add_epi32(_mm512_load_si512(Y.gray_offset[s]),
                                        _mm512_add_epi32(_mm512_mullo_epi32(y0, width), x0));
  const __m512i row1 = _mm512_add_epi32(row0, _mm512_mullo_epi32(dy, width));
  const __m512i zero = _mm512_setzero_si512();
  const __m512i g0 = _mm512_mask_i32gather_epi32(zero, ok, row0, im.gray, 1);
  const __m512i g1 = _mm512_mask_i32gather_epi32(zero, ok, row1, im.gray, 1);
  const __m512i shift = _mm512_slli_epi32(dx, 3);
  const __m512 top = LerpAvx512(ByteAvx512(g0, zero), ByteAvx512(g0, shift), fx);
  const __m512 bottom = LerpAvx512(ByteAvx512(g1, zero), ByteAvx512(g1, shift), fx);
  out->lum = LerpAvx512(top, bottom, fy);
  const __m512i one = _mm512_set1_epi32(1);
  const __m512 half = _mm512_set1_ps(0.5f);
  const __m512i cx = _mm512_min_epi32(_mm512_cvttps_epi32(_mm512_add_ps(u, half)), _mm512_sub_epi32(width, one));
  const __m512i cy = _mm512_min_epi32(_mm512_cvttps_epi32(_mm512_add_ps(v, half)), _mm512_sub_epi32(height, one));
  const __m512i cidx = _mm512_add_epi32(_mm512_load_si512(Y.census_offset[s]),
                                        _mm512_add_epi32(_mm512_mullo_epi32(cy, width), cx));
  out->code_lo = _mm512_mask_i32gather_epi64(zero, static_cast<__mmask8>(ok), _mm512_castsi512_si256(cidx), im.census, 8);
  out->code_hi = _mm512_mask_i32gather_epi64(zero, static_cast<__mmask8>(ok >> 8), _mm512_extracti64x4_epi64(cidx, 1),
                                             im.census, 8);
  out->w = _mm512_load_ps(L.weight[s]);
  out->ok = ok;
}

// A cost table's first 64 entries in four registers: lookups by two permutes and a blend
// instead of a gather (a 16-lane gather is the kernel's most expensive instruction).
struct TableAvx512 {
  __m512 q[4];
  float last = 0.0f;  // entry 64 where the table has one (a 64-bit census window's all-different codes)
  // `entries`: 64 (the luminance table) or more (the census table's 65 and up).
  LFD_AVX512 TableAvx512(const float* table, int entries) {
    for (int k = 0; k < 4; ++k) q[k] = _mm512_load_ps(table + 16 * k);
    if (entries > 64) last = table[64];
  }
  // Entries 0 … 63.
  LFD_AVX512 __m512 Lookup(__m512i index) const {
    const __m512 lo = _mm512_permutex2var_ps(q[0], index, q[1]), hi = _mm512_permutex2var_ps(q[2], index, q[3]);
    return _mm512_mask_blend_ps(_mm512_test_epi32_mask(index, _mm512_set1_epi32(32)), lo, hi);
  }
  // Entries 0 … 64.
  LFD_AVX512 __m512 LookupWithLast(__m512i index) const {
    return _mm512_mask_blend_ps(_mm512_cmpeq_epi32_mask(index, _mm512_set1_epi32(64)), Lookup(index), _mm512_set1_ps(last));
  }
};

LFD_AVX512 void SweepCostsAvx512(const SweepLanes& L, const SweepLanesLayout& Y, const SweepImages& im,
                                 const SweepCostTables& tab, uint32_t active, float* cost) {
  Avx512Slot slot[kSweepMaxCameras];
  const __m512 t = _mm512_load_ps(L.t);
  for (int s = 0; s < L.slots; ++s) SampleSlotAvx512(L, Y, im, s, t, &slot[s]);
  __m512 sum = _mm512_setzero_ps(), norm = _mm512_setzero_ps();
  const __m512 half = _mm512_set1_ps(0.5f);
  const __m512i max_dl = _mm512_set1_epi32(kSweepLuminanceSteps - 1);
  const TableAvx512 luminance(tab.luminance, kSweepLuminanceSteps), census(tab.census, std::size(tab.census));
  for (int i = 0; i < L.slots; ++i) {
    for (int j = i + 1; j < L.slots; ++j) {
      const __mmask16 pair = slot[i].ok & slot[j].ok;
      const __m512 ww = _mm512_mul_ps(slot[i].w, slot[j].w);
      const __m512 diff = _mm512_abs_ps(_mm512_sub_ps(slot[i].lum, slot[j].lum));
      const __m512i dl = _mm512_min_epi32(max_dl, _mm512_cvttps_epi32(_mm512_add_ps(diff, half)));
      const __m512 lt = luminance.Lookup(dl);
      const __m256i c_lo = _mm512_cvtepi64_epi32(_mm512_popcnt_epi64(_mm512_xor_si512(slot[i].code_lo, slot[j].code_lo)));
      const __m256i c_hi = _mm512_cvtepi64_epi32(_mm512_popcnt_epi64(_mm512_xor_si512(slot[i].code_hi, slot[j].code_hi)));
      const __m512i dc = _mm512_inserti64x4(_mm512_castsi256_si512(c_lo), c_hi, 1);
      const __m512 ct = census.LookupWithLast(dc);
      sum = _mm512_mask_add_ps(sum, pair, sum, _mm512_mul_ps(ww, _mm512_add_ps(lt, ct)));
      norm = _mm512_mask_add_ps(norm, pair, norm, ww);
    }
  }
  const __mmask16 has = _mm512_cmp_ps_mask(norm, _mm512_setzero_ps(), _CMP_GT_OQ);
  const __m512 result = _mm512_mask_div_ps(_mm512_set1_ps(kNoCost), has, sum, norm);
  _mm512_mask_storeu_ps(cost, static_cast<__mmask16>(active), result);
}

LFD_AVX512 void SweepColoursAvx512(const SweepLanes& L, const SweepLanesLayout& Y, const SweepImages& im,
                                   uint32_t active, uint8_t* bgr) {
  const __m512 t = _mm512_load_ps(L.t);
  __m512 sum[3] = {_mm512_setzero_ps(), _mm512_setzero_ps(), _mm512_setzero_ps()}, norm = _mm512_setzero_ps();
  for (int s = 0; s < L.slots; ++s) {
    __m512 u, v;
    __mmask16 ok;
    __m512i width, height, x0, y0, dx, dy;
    PositionAvx512(L, Y, s, t, true, &u, &v, &ok, &width, &height);
    CornersAvx512(u, v, width, height, &x0, &y0, &dx, &dy);
    const __m512 fx = _mm512_sub_ps(u, _mm512_cvtepi32_ps(x0)), fy = _mm512_sub_ps(v, _mm512_cvtepi32_ps(y0));
    const __m512i three = _mm512_set1_epi32(3);
    const __m512i row_bytes = _mm512_mullo_epi32(width, three);
    const __m512i a0 = _mm512_add_epi32(_mm512_load_si512(Y.bgr_offset[s]),
                                        _mm512_add_epi32(_mm512_mullo_epi32(y0, row_bytes), _mm512_mullo_epi32(x0, three)));
    const __m512i a1 = _mm512_add_epi32(a0, _mm512_mullo_epi32(dx, three));
    const __m512i c0 = _mm512_add_epi32(a0, _mm512_mullo_epi32(dy, row_bytes));
    const __m512i c1 = _mm512_add_epi32(c0, _mm512_mullo_epi32(dx, three));
    const __m512i zero = _mm512_setzero_si512();
    const __m512i g00 = _mm512_mask_i32gather_epi32(zero, ok, a0, im.bgr, 1);
    const __m512i g01 = _mm512_mask_i32gather_epi32(zero, ok, a1, im.bgr, 1);
    const __m512i g10 = _mm512_mask_i32gather_epi32(zero, ok, c0, im.bgr, 1);
    const __m512i g11 = _mm512_mask_i32gather_epi32(zero, ok, c1, im.bgr, 1);
    const __m512 wt = _mm512_load_ps(L.weight[s]);
    for (int ch = 0; ch < 3; ++ch) {
      const __m512i shift = _mm512_set1_epi32(8 * ch);
      const __m512 top = LerpAvx512(ByteAvx512(g00, shift), ByteAvx512(g01, shift), fx);
      const __m512 bottom = LerpAvx512(ByteAvx512(g10, shift), ByteAvx512(g11, shift), fx);
      sum[ch] = _mm512_mask_add_ps(sum[ch], ok, sum[ch], _mm512_mul_ps(wt, LerpAvx512(top, bottom, fy)));
    }
    norm = _mm512_mask_add_ps(norm, ok, norm, wt);
  }
  const __mmask16 has = _mm512_cmp_ps_mask(norm, _mm512_setzero_ps(), _CMP_GT_OQ);
  alignas(64) int32_t out[3][16];
  for (int ch = 0; ch < 3; ++ch) {
    const __m512 value = _mm512_min_ps(_mm512_set1_ps(255.0f), _mm512_add_ps(_mm512_div_ps(sum[ch], norm), _mm512_set1_ps(0.5f)));
    _mm512_store_si512(out[ch], _mm512_maskz_cvttps_epi32(has, value));
  }
  for (int k = 0; k < kSweepLanes; ++k) {
    if (!(active >> k & 1)) continue;
    for (int ch = 0; ch < 3; ++ch) bgr[3 * k + ch] = static_cast<uint8_t>(out[ch][k]);
  }
}

// One slot's cameras over a block: all the same (uniform), two (the first lane's and the last
// lane's), or any.
struct SlotCamerasAvx512 {
  int first, last;
  bool uniform, two;
  __mmask16 is_last;
  // Entry `field` of each lane's camera in a table of `stride` floats per camera (`index`:
  // each lane's entry, for the gather).
  LFD_AVX512 __m512 Pick(const float* table, int stride, int field, __m512i index) const {
    if (uniform) return _mm512_set1_ps(table[stride * first + field]);
    if (two) {
      return _mm512_mask_blend_ps(is_last, _mm512_set1_ps(table[stride * first + field]),
                                  _mm512_set1_ps(table[stride * last + field]));
    }
    return _mm512_i32gather_ps(index, table, 4);
  }
  // The same for a table of 32-bit integers.
  LFD_AVX512 __m512i Pick(const int32_t* table, int stride, int field, __m512i index) const {
    if (uniform) return _mm512_set1_epi32(table[stride * first + field]);
    if (two) {
      return _mm512_mask_blend_epi32(is_last, _mm512_set1_epi32(table[stride * first + field]),
                                     _mm512_set1_epi32(table[stride * last + field]));
    }
    return _mm512_i32gather_epi32(index, table, 4);
  }
};

LFD_AVX512 void LoadRaysAvx512(const SweepRayBlock& block, int slots, const float* projections,
                               const SweepImages& images, SweepLanes* lanes, SweepLanesLayout* layout,
                               const float* centres) {
  lanes->slots = slots;
  const int* table = reinterpret_cast<const int*>(images.cameras.data());
  const __mmask16 in = static_cast<__mmask16>((1u << block.count) - 1);
  __m512 o[4], d[4];
  for (int c = 0; c < 4; ++c) {
    o[c] = _mm512_loadu_ps(block.origin[c]);
    d[c] = _mm512_loadu_ps(block.step[c]);
  }
  for (int s = 0; s < slots; ++s) {
    const __m512i camera =
        _mm512_maskz_mov_epi32(in, _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(block.camera[s]))));
    const __m512i weight8 =
        _mm512_maskz_mov_epi32(in, _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(block.weight[s]))));
    const __m512 w = _mm512_div_ps(_mm512_cvtepi32_ps(weight8), _mm512_set1_ps(255.0f));
    // Neighbouring rays mostly share their cameras: then one camera's row, not a gather; where
    // the slot's camera changes within the block, nearly always to one other camera: the two
    // cameras' rows blended.
    const int first_camera = block.count > 0 ? block.camera[s][0] : 0;
    const int last_camera = block.count > 0 ? block.camera[s][block.count - 1] : 0;
    const __mmask16 same = _mm512_cmpeq_epi32_mask(camera, _mm512_set1_epi32(first_camera));
    const __mmask16 is_last = _mm512_cmpeq_epi32_mask(camera, _mm512_set1_epi32(last_camera));
    const bool uniform = (same & in) == in;  // (a __mmask16's ~ would promote to int)
    const bool two = !uniform && ((same | is_last) & in) == in;
    const __m512i row = _mm512_mullo_epi32(camera, _mm512_set1_epi32(12));
    const SlotCamerasAvx512 cams{first_camera, last_camera, uniform, two, is_last};
    float* a_out[3] = {lanes->ax[s], lanes->ay[s], lanes->az[s]};
    float* b_out[3] = {lanes->bx[s], lanes->by[s], lanes->bz[s]};
    for (int r = 0; r < 3; ++r) {
      __m512 p[4];
      for (int c = 0; c < 4; ++c) {
        p[c] = cams.Pick(projections, 12, 4 * r + c, _mm512_add_epi32(row, _mm512_set1_epi32(4 * r + c)));
      }
      const __m512 a = _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(p[0], o[0]), _mm512_mul_ps(p[1], o[1])),
                                                   _mm512_mul_ps(p[2], o[2])),
                                     _mm512_mul_ps(p[3], o[3]));
      const __m512 b = _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(p[0], d[0]), _mm512_mul_ps(p[1], d[1])),
                                                   _mm512_mul_ps(p[2], d[2])),
                                     _mm512_mul_ps(p[3], d[3]));
      float* c_out[3] = {lanes->cx[s], lanes->cy[s], lanes->cz[s]};
      if (centres) {
        const __m512 e = cams.Pick(centres, 3, r,
                                 _mm512_add_epi32(_mm512_mullo_epi32(camera, _mm512_set1_epi32(3)), _mm512_set1_epi32(r)));
        _mm512_store_ps(a_out[r], e);
        _mm512_store_ps(b_out[r], _mm512_sub_ps(a, e));
        _mm512_store_ps(c_out[r], b);
      } else {
        _mm512_store_ps(a_out[r], a);
        _mm512_store_ps(b_out[r], b);
        _mm512_store_ps(c_out[r], _mm512_setzero_ps());
      }
    }
    _mm512_store_ps(lanes->weight[s], w);
    _mm512_store_si512(lanes->camera[s], camera);
    const __m512i entry = _mm512_mullo_epi32(camera, _mm512_set1_epi32(6));
    int32_t* fields[6] = {layout->gray_offset[s], layout->census_offset[s], layout->bgr_offset[s],
                          layout->width[s],       layout->height[s],        reinterpret_cast<int32_t*>(layout->scale[s])};
    for (int f = 0; f < 6; ++f) {
      _mm512_store_si512(fields[f], cams.Pick(table, 6, f, _mm512_add_epi32(entry, _mm512_set1_epi32(f))));
    }
  }
}

#endif  // LFD_SWEEP_X86

bool Supports(SweepIsa isa) {
#ifdef LFD_SWEEP_X86
  switch (isa) {
    case SweepIsa::kPortable:
      return true;
    case SweepIsa::kAvx2:
      return __builtin_cpu_supports("avx2");
    case SweepIsa::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512vpopcntdq");
  }
  return false;
#else
  return isa == SweepIsa::kPortable;
#endif
}

SweepIsa InitialIsa() {
  SweepIsa best = BestSweepIsa();
  if (const char* env = std::getenv("LFD_SWEEP_ISA")) {
    for (SweepIsa isa : {SweepIsa::kPortable, SweepIsa::kAvx2, SweepIsa::kAvx512}) {
      if (SweepIsaName(isa) == env && Supports(isa)) return isa;
    }
  }
  return best;
}

std::atomic<int>& ActiveIsa() {
  static std::atomic<int> isa{static_cast<int>(InitialIsa())};
  return isa;
}

}  // namespace

std::string_view SweepIsaName(SweepIsa isa) {
  switch (isa) {
    case SweepIsa::kPortable:
      return "portable";
    case SweepIsa::kAvx2:
      return "avx2";
    case SweepIsa::kAvx512:
      return "avx512";
  }
  return "?";
}

SweepIsa BestSweepIsa() {
  static const SweepIsa best = Supports(SweepIsa::kAvx512) ? SweepIsa::kAvx512
                               : Supports(SweepIsa::kAvx2) ? SweepIsa::kAvx2
                                                           : SweepIsa::kPortable;
  return best;
}

SweepIsa ActiveSweepIsa() { return static_cast<SweepIsa>(ActiveIsa().load(std::memory_order_relaxed)); }

SweepIsa SetSweepIsa(SweepIsa isa) {
  LFD_REQUIRE(Supports(isa), "the depth sweep's {} kernels need a processor with {}", SweepIsaName(isa),
              isa == SweepIsa::kAvx2 ? "AVX2" : "AVX-512 F/DQ/BW/VL and VPOPCNTDQ");
  return static_cast<SweepIsa>(ActiveIsa().exchange(static_cast<int>(isa)));
}

void SweepLoadRays(SweepIsa isa, const SweepRayBlock& block, int slots, const float* projections,
                   const SweepImages& images, SweepLanes* lanes, SweepLanesLayout* layout, const float* centres) {
  lanes->straight = centres == nullptr;  // (radial lanes have a c term)
#ifdef LFD_SWEEP_X86
  if (isa == SweepIsa::kAvx512) return LoadRaysAvx512(block, slots, projections, images, lanes, layout, centres);
  if (isa == SweepIsa::kAvx2) return LoadRaysAvx2(block, slots, projections, images, lanes, layout, centres);
#endif
  LoadRaysPortable(block, slots, projections, images, lanes, layout, centres);
}

void SweepCosts(SweepIsa isa, const SweepLanes& lanes, const SweepLanesLayout& layout, const SweepImages& images,
                const SweepCostTables& tables, uint32_t active, float* cost) {
#ifdef LFD_SWEEP_X86
  if (isa == SweepIsa::kAvx512) return SweepCostsAvx512(lanes, layout, images, tables, active, cost);
  if (isa == SweepIsa::kAvx2) return SweepCostsAvx2(lanes, layout, images, tables, active, cost);
#endif
  for (int l = 0; l < kSweepLanes; ++l) {
    if (active >> l & 1) cost[l] = CostOfLane(lanes, layout, images, tables, l);
  }
}

void SweepColours(SweepIsa isa, const SweepLanes& lanes, const SweepLanesLayout& layout, const SweepImages& images,
                  uint32_t active, uint8_t* bgr) {
#ifdef LFD_SWEEP_X86
  if (isa == SweepIsa::kAvx512) return SweepColoursAvx512(lanes, layout, images, active, bgr);
  if (isa == SweepIsa::kAvx2) return SweepColoursAvx2(lanes, layout, images, active, bgr);
#endif
  for (int l = 0; l < kSweepLanes; ++l) {
    if (active >> l & 1) ColourOfLane(lanes, layout, images, l, bgr + 3 * l);
  }
}

}  // namespace lfd
