#include "lfd/lightfield/plain_converter.h"

#include <algorithm>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <tmmintrin.h>
#endif

#include "lfd/util/bilinear.h"
#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

// What the gather needs of a camera image, kept in one small array (not cv::Mat headers).
struct ImageView {
  const uint8_t* data;
  size_t step;
  int cols, rows;
};

// The footprint rule and sampler are util/bilinear.h's, shared with the usage masks and the
// emulator; entries hold positions in the same 1/16 px.
static_assert(ConversionEntry::kSubpixel == kSubpixel, "conversion entries use the shared sample positions");
using Footprint = BilinearFootprint;
inline Footprint Locate(uint16_t u, uint16_t v) { return LocateBilinear(u, v); }

// Whether the SIMD paths may sample there: x0 ∈ [0, cols − 3] and y0 ∈ [0, rows − 2] keep the
// 8 bytes they read from texel x0 (2 past texel x0 + 1) inside both rows. One unsigned compare
// each.
inline bool RowLoadsFit(const Footprint& f, int cols, int rows) {
  return static_cast<unsigned>(f.x0) <= static_cast<unsigned>(cols - 3) &&
         static_cast<unsigned>(f.y0) <= static_cast<unsigned>(rows - 2);
}

// Camera 0's blend weight in 1/4096.
inline uint32_t BlendWeight(const ConversionEntry& e) { return (static_cast<uint32_t>(e.weight0) + 8) >> 4; }

// Bilinear sample in 1/16 px fixed point; returns colour × 256.
inline void Bilinear(const ImageView& image, uint16_t u, uint16_t v, uint32_t* c) {
  SampleBilinear(image.data, image.step, image.cols, image.rows, u, v, c);
}

// What every conversion entry point checks before it reads a pixel: one 8-bit BGR image per
// camera, each of its camera's size (and, for the planned gather, continuous), so that a
// library caller's mistake is an InputError, never a read outside an image.
void CheckImagesAgainstSizes(const std::vector<std::pair<int, int>>& sizes, const std::vector<cv::Mat>& cameras,
                             bool continuous, const std::vector<Camera>* named) {
  LFD_REQUIRE(cameras.size() == sizes.size(), "conversion: {} camera images, expected {} (one per camera)",
              cameras.size(), sizes.size());
  for (size_t i = 0; i < cameras.size(); ++i) {
    const cv::Mat& m = cameras[i];
    const auto [w, h] = sizes[i];
    const std::string name = named ? (*named)[i].name : fmt::format("{}", i);
    LFD_REQUIRE(m.type() == CV_8UC3, "conversion: camera {} image is of type {}, expected CV_8UC3 (8-bit BGR)", name,
                cv::typeToString(m.type()));
    LFD_REQUIRE(m.cols == w && m.rows == h, "conversion: camera {} image is {}×{}, expected {}×{}", name, m.cols,
                m.rows, w, h);
    LFD_REQUIRE(!continuous || m.isContinuous(),
                "conversion: camera {} image is a view into a larger image; the planned gather needs a continuous "
                "image (clone it)", name);
  }
}

std::vector<std::pair<int, int>> SizesOf(const std::vector<Camera>& cameras) {
  std::vector<std::pair<int, int>> sizes;
  for (const Camera& c : cameras) sizes.emplace_back(c.width, c.height);
  return sizes;
}

std::vector<ImageView> Views(const std::vector<cv::Mat>& cameras) {
  std::vector<ImageView> views;
  for (const cv::Mat& m : cameras) views.push_back({m.data, m.step[0], m.cols, m.rows});
  return views;
}

inline void Gather(const ConversionEntry& e, const ImageView* cameras, uint8_t* bgr) {
  if (e.empty()) {
    bgr[0] = bgr[1] = bgr[2] = 0;
    return;
  }
  uint32_t a[3], b[3];
  Bilinear(cameras[e.camera[0]], e.u[0], e.v[0], a);
  Bilinear(cameras[e.camera[1]], e.u[1], e.v[1], b);
  // Blend with 12-bit weights: (a·w + b·(4096 − w)) / 2^20, all in 32 bits (a, b ≤ 255·256).
  const uint32_t w0 = BlendWeight(e), w1 = 4096 - w0;
  for (int k = 0; k < 3; ++k) bgr[k] = static_cast<uint8_t>((a[k] * w0 + b[k] * w1 + (1u << 19)) >> 20);
}

#if defined(__x86_64__) || defined(__i386__)
#define LFD_GATHER_SSSE3 1
// The same arithmetic with SSSE3, bit-identical to Gather: per sample, both rows' texel pairs
// in one register, interleaved per channel ([B0 B1 G0 G1 R0 R1] per row), horizontal weights
// by maddubs (≤ 255·16), vertical ones by 16-bit multiplies (sums ≤ 255·256 fit exactly), the
// blend in 32 bits. Chosen at run time, so the build needs no -m flags.
#define LFD_SSSE3 __attribute__((target("ssse3")))

LFD_SSSE3 inline __m128i LoadRows(const uint8_t* r0, const uint8_t* r1) {
  return _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(r0)),
                            _mm_loadl_epi64(reinterpret_cast<const __m128i*>(r1)));
}

// Per fraction f (0…15): the horizontal byte weights (16 − f, f) for maddubs, and the vertical
// 16-bit weights, 16 − f for the top row's lanes and f for the bottom row's.
struct BilinearWeights {
  alignas(16) int16_t horizontal[16][8];
  alignas(16) int16_t vertical[16][8];
  BilinearWeights() {
    for (int f = 0; f < 16; ++f) {
      for (int i = 0; i < 8; ++i) {
        horizontal[f][i] = static_cast<int16_t>((f << 8) | (16 - f));
        vertical[f][i] = static_cast<int16_t>(i < 4 ? 16 - f : f);
      }
    }
  }
};
const BilinearWeights kWeights;

// Colour × 256 as 16-bit lanes [B G R · · · · ·] of the footprint whose top-left texel is at
// r0 (rows `step` apart).
LFD_SSSE3 inline __m128i SampleRows(const uint8_t* r0, size_t step, int fx, int fy) {
  const __m128i texels = LoadRows(r0, r0 + step);
  const __m128i interleave = _mm_setr_epi8(0, 3, 1, 4, 2, 5, -1, -1, 8, 11, 9, 12, 10, 13, -1, -1);
  const __m128i rows = _mm_maddubs_epi16(_mm_shuffle_epi8(texels, interleave),
                                         _mm_load_si128(reinterpret_cast<const __m128i*>(kWeights.horizontal[fx])));
  const __m128i weighted =
      _mm_mullo_epi16(rows, _mm_load_si128(reinterpret_cast<const __m128i*>(kWeights.vertical[fy])));
  return _mm_add_epi16(weighted, _mm_srli_si128(weighted, 8));
}

// false when the footprint, or the 8-byte row loads, could leave the image (then the scalar
// path takes the pixel).
LFD_SSSE3 inline bool BilinearSsse3(const ImageView& image, uint16_t u, uint16_t v, __m128i* colour) {
  const Footprint f = Locate(u, v);
  if (!RowLoadsFit(f, image.cols, image.rows)) return false;
  *colour = SampleRows(image.data + image.step * static_cast<size_t>(f.y0) + 3 * f.x0, image.step, f.fx, f.fy);
  return true;
}

// 16-bit lanes × a 12-bit weight, as 32-bit lanes.
LFD_SSSE3 inline __m128i Widen(__m128i x, __m128i w) {
  return _mm_unpacklo_epi16(_mm_mullo_epi16(x, w), _mm_mulhi_epu16(x, w));
}

// (a·w0 + b·(4096 − w0)) / 2^20 per channel; the colour in the low 3 bytes (the 4th is 0).
LFD_SSSE3 inline uint32_t BlendSsse3(__m128i a, __m128i b, uint32_t w0) {
  const __m128i blended = _mm_srli_epi32(
      _mm_add_epi32(_mm_add_epi32(Widen(a, _mm_set1_epi16(static_cast<int16_t>(w0))),
                                  Widen(b, _mm_set1_epi16(static_cast<int16_t>(4096 - w0)))),
                    _mm_set1_epi32(1 << 19)),
      20);
  const __m128i bytes = _mm_packus_epi16(_mm_packs_epi32(blended, blended), _mm_setzero_si128());
  return static_cast<uint32_t>(_mm_cvtsi128_si32(bytes)) & 0xFFFFFFu;
}

// The scalar path's colour in the same form.
inline uint32_t GatherPacked(const ConversionEntry& e, const ImageView* cameras) {
  uint8_t bgr[4] = {0, 0, 0, 0};
  Gather(e, cameras, bgr);
  uint32_t c;
  std::memcpy(&c, bgr, 4);
  return c;
}

// Four-byte stores run one byte into the next pixel, which is written next; the row's last
// pixel is stored as three bytes, so no other row is touched.
inline void StorePixel(uint8_t* row, int x, int w, uint32_t c) {
  if (x + 1 < w) {
    std::memcpy(row + 3 * x, &c, 4);
  } else {
    std::memcpy(row + 3 * x, &c, 3);
  }
}

LFD_SSSE3 void GatherRowSsse3(const ConversionEntry* e, int w, const ImageView* cameras, uint8_t* row) {
  for (int x = 0; x < w; ++x) {
    __m128i a, b;
    const bool simd = !e[x].empty() && BilinearSsse3(cameras[e[x].camera[0]], e[x].u[0], e[x].v[0], &a) &&
                      BilinearSsse3(cameras[e[x].camera[1]], e[x].u[1], e[x].v[1], &b);
    StorePixel(row, x, w, simd ? BlendSsse3(a, b, BlendWeight(e[x])) : GatherPacked(e[x], cameras));
  }
}

LFD_SSSE3 void PlannedRowSsse3(const PlannedPixel* p, const ConversionEntry* e, int w, const ImageView* cameras,
                               uint8_t* row) {
  for (int x = 0; x < w; ++x) {
    uint32_t c;
    if (p[x].fast) {
      const ImageView& c0 = cameras[p[x].camera[0]];
      const ImageView& c1 = cameras[p[x].camera[1]];
      const __m128i a = SampleRows(c0.data + p[x].offset[0], c0.step, p[x].fraction[0] & 15, p[x].fraction[0] >> 4);
      const __m128i b = SampleRows(c1.data + p[x].offset[1], c1.step, p[x].fraction[1] & 15, p[x].fraction[1] >> 4);
      c = BlendSsse3(a, b, p[x].blend);
    } else {
      c = GatherPacked(e[x], cameras);
    }
    StorePixel(row, x, w, c);
  }
}

bool HasSsse3() {
  static const bool has = __builtin_cpu_supports("ssse3");
  return has;
}
#endif

// One output row from its entries.
inline void GatherRow(const ConversionEntry* e, int w, const ImageView* cameras, uint8_t* row) {
#ifdef LFD_GATHER_SSSE3
  if (HasSsse3()) return GatherRowSsse3(e, w, cameras, row);
#endif
  for (int x = 0; x < w; ++x) Gather(e[x], cameras, row + 3 * x);
}

}  // namespace

void ApplyEntry(const ConversionEntry& e, const std::vector<cv::Mat>& cameras, uint8_t* bgr) {
  std::vector<std::pair<int, int>> sizes;
  for (const cv::Mat& m : cameras) {
    LFD_REQUIRE(m.type() == CV_8UC3, "conversion: camera images must be 8-bit BGR");
    sizes.emplace_back(m.cols, m.rows);
  }
  LFD_REQUIRE(EntryFitsCameras(e, sizes), "conversion: the entry samples cameras {} and {} outside the {} images given",
              e.camera[0], e.camera[1], cameras.size());
  const std::vector<ImageView> views = Views(cameras);
  Gather(e, views.data(), bgr);
}

void CheckCameraImages(const Rig& rig, const std::vector<cv::Mat>& cameras) {
  CheckImagesAgainstSizes(SizesOf(rig.cameras), cameras, false, &rig.cameras);
}

cv::Mat ConvertModule(const ConversionTable& table, int module, const std::vector<cv::Mat>& cameras) {
  cv::Mat out;
  ConvertModule(table, module, cameras, &out);
  return out;
}

void ConvertModule(const ConversionTable& table, int module, const std::vector<cv::Mat>& cameras, cv::Mat* out) {
  CheckImagesAgainstSizes(table.camera_sizes(), cameras, false, nullptr);
  const std::vector<ImageView> views = Views(cameras);
  const std::vector<ConversionEntry>& entries = table.entries(module);
  const int w = table.width(module), h = table.height(module);
  out->create(h, w, CV_8UC3);  // kept when it already is this size
  ParallelFor(h, 16, [&](int64_t begin, int64_t end, int) {
    for (int64_t y = begin; y < end; ++y) {
      uint8_t* row = out->ptr<uint8_t>(static_cast<int>(y));
      GatherRow(&entries[static_cast<size_t>(y) * w], w, views.data(), row);
    }
  });
}

GatherPlan::GatherPlan(const ConversionTable& table, const Rig& rig) : table_(&table) {
  LFD_REQUIRE(SizesOf(rig.cameras) == table.camera_sizes(),
              "gather plan: rig {} ({} cameras) is not the rig the table was made for ({} cameras of other sizes)",
              rig.name, rig.cameras.size(), table.camera_count());
  camera_sizes_ = table.camera_sizes();
  for (int m = table.first_module(); m < table.last_module(); ++m) {
    const std::vector<ConversionEntry>& entries = table.entries(m);
    std::vector<PlannedPixel> planned(entries.size());
    ParallelFor(static_cast<int64_t>(entries.size()), 4096, [&](int64_t begin, int64_t end, int) {
      for (int64_t i = begin; i < end; ++i) {
        const ConversionEntry& e = entries[static_cast<size_t>(i)];
        PlannedPixel& p = planned[static_cast<size_t>(i)];
        p = PlannedPixel{};
        if (e.empty()) continue;
        bool fast = true;
        for (int k = 0; k < 2; ++k) {
          const auto [cols, rows] = camera_sizes_[e.camera[k]];
          const Footprint f = Locate(e.u[k], e.v[k]);
          fast = fast && RowLoadsFit(f, cols, rows);
          p.offset[k] = fast ? static_cast<uint32_t>((static_cast<size_t>(f.y0) * cols + f.x0) * 3) : 0;
          p.camera[k] = e.camera[k];
          p.fraction[k] = static_cast<uint8_t>(f.fx | (f.fy << 4));
        }
        p.blend = static_cast<uint16_t>(BlendWeight(e));
        p.fast = fast ? 1 : 0;
      }
    });
    pixels_.push_back(std::move(planned));
  }
}

void GatherPlan::Convert(int module, const std::vector<cv::Mat>& cameras, cv::Mat* out) const {
  CheckImagesAgainstSizes(camera_sizes_, cameras, true, nullptr);
  const std::vector<ImageView> views = Views(cameras);
  const std::vector<ConversionEntry>& entries = table_->entries(module);
  const std::vector<PlannedPixel>& planned = pixels_.at(static_cast<size_t>(module - table_->first_module()));
  const int w = table_->width(module), h = table_->height(module);
  out->create(h, w, CV_8UC3);
  ParallelFor(h, 16, [&](int64_t begin, int64_t end, int) {
    for (int64_t y = begin; y < end; ++y) {
      uint8_t* row = out->ptr<uint8_t>(static_cast<int>(y));
      const size_t first = static_cast<size_t>(y) * w;
#ifdef LFD_GATHER_SSSE3
      if (HasSsse3()) {
        PlannedRowSsse3(&planned[first], &entries[first], w, views.data(), row);
        continue;
      }
#endif
      for (int x = 0; x < w; ++x) Gather(entries[first + x], views.data(), row + 3 * x);
    }
  });
}

cv::Mat ConvertModuleOnTheFly(const EntryComputer& computer, const Display& display, int module,
                              const std::vector<cv::Mat>& cameras) {
  LFD_REQUIRE(&display == computer.geometry().display, "conversion: the display is not the entry computer's");
  LFD_REQUIRE(module >= 0 && module < display.num_modules(), "conversion: module {} out of range 0:{}", module,
              display.num_modules());
  CheckImagesAgainstSizes(SizesOf(computer.geometry().rig->cameras), cameras, false, &computer.geometry().rig->cameras);
  const ModuleProjection& p = display.module(module);
  const std::vector<ImageView> views = Views(cameras);
  cv::Mat out(p.height(), p.width(), CV_8UC3);
  ParallelFor(p.height(), 8, [&](int64_t begin, int64_t end, int) {
    for (int64_t y = begin; y < end; ++y) {
      uint8_t* row = out.ptr<uint8_t>(static_cast<int>(y));
      for (int x = 0; x < p.width(); ++x) {
        Gather(computer.Compute(module, Eigen::Vector2d(x + 0.5, y + 0.5)), views.data(), row + 3 * x);
      }
    }
  });
  return out;
}

}  // namespace lfd
