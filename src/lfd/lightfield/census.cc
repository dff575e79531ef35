#include "lfd/lightfield/census.h"

#include <opencv2/core.hpp>

#include "lfd/util/error.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#define LFD_CENSUS_SSE2 1
#endif

namespace lfd {
namespace {

// Bytes 0/1 planes → codes: plane j holds bit byte j of 16 pixels' codes. Plain C++; also the
// tail of every row.
void CensusRowScalar(const cv::Mat& padded, int y, int x_begin, int x_end, int rx, int ry, int ww, int wh,
                     uint64_t* out) {
  const uint8_t* centre_row = padded.ptr<uint8_t>(y + ry) + rx;
  for (int x = x_begin; x < x_end; ++x) {
    const uint8_t c = centre_row[x];
    uint64_t code = 0;
    int bit = 0;
    for (int dy = 0; dy < wh; ++dy) {
      const uint8_t* row = padded.ptr<uint8_t>(y + dy);
      for (int dx = 0; dx < ww; ++dx) {
        if (dy == ry && dx == rx) continue;
        code |= static_cast<uint64_t>(row[x + dx] < c) << bit;
        ++bit;
      }
    }
    out[x] = code;
  }
}

#ifdef LFD_CENSUS_SSE2
// 16 pixels at a time: one unsigned compare per window pixel sets that bit in a byte plane of
// the 16 codes; eight byte planes are then transposed into the 16 64-bit codes. SSE2 is part
// of x86-64, so this needs no run-time dispatch. Same bits as CensusRowScalar.
int CensusRowSse2(const cv::Mat& padded, int y, int width, int rx, int ry, int ww, int wh, uint64_t* out) {
  const __m128i sign = _mm_set1_epi8(static_cast<char>(0x80));
  const uint8_t* centre_row = padded.ptr<uint8_t>(y + ry) + rx;
  // The window's pixels in bit order (the centre skipped): each byte plane then gathers its
  // eight bits in one register instead of through a runtime-indexed array in memory.
  const uint8_t* window[64];
  int bits = 0;
  for (int dy = 0; dy < wh; ++dy) {
    for (int dx = 0; dx < ww; ++dx) {
      if (dy != ry || dx != rx) window[bits++] = padded.ptr<uint8_t>(y + dy) + dx;
    }
  }
  int x = 0;
  for (; x + 16 <= width; x += 16) {
    const __m128i c = _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(centre_row + x)), sign);
    __m128i planes[8];
    for (int p = 0; p < 8; ++p) {
      __m128i plane = _mm_setzero_si128();
      for (int b = 0; b < 8 && 8 * p + b < bits; ++b) {
        const __m128i n = _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(window[8 * p + b] + x)), sign);
        const __m128i darker = _mm_cmplt_epi8(n, c);  // signed compare of sign-flipped bytes = unsigned
        plane = _mm_or_si128(plane, _mm_and_si128(darker, _mm_set1_epi8(static_cast<char>(1 << b))));
      }
      planes[p] = plane;
    }
    // Transpose: bytes (P0[i], …, P7[i]) → code i.
    const __m128i a0 = _mm_unpacklo_epi8(planes[0], planes[1]), a1 = _mm_unpackhi_epi8(planes[0], planes[1]);
    const __m128i b0 = _mm_unpacklo_epi8(planes[2], planes[3]), b1 = _mm_unpackhi_epi8(planes[2], planes[3]);
    const __m128i c0 = _mm_unpacklo_epi8(planes[4], planes[5]), c1 = _mm_unpackhi_epi8(planes[4], planes[5]);
    const __m128i d0 = _mm_unpacklo_epi8(planes[6], planes[7]), d1 = _mm_unpackhi_epi8(planes[6], planes[7]);
    const __m128i lo[4] = {_mm_unpacklo_epi16(a0, b0), _mm_unpackhi_epi16(a0, b0), _mm_unpacklo_epi16(a1, b1),
                           _mm_unpackhi_epi16(a1, b1)};
    const __m128i hi[4] = {_mm_unpacklo_epi16(c0, d0), _mm_unpackhi_epi16(c0, d0), _mm_unpacklo_epi16(c1, d1),
                           _mm_unpackhi_epi16(c1, d1)};
    for (int q = 0; q < 4; ++q) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x + 4 * q), _mm_unpacklo_epi32(lo[q], hi[q]));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x + 4 * q + 2), _mm_unpackhi_epi32(lo[q], hi[q]));
    }
  }
  return x;
}
#endif

}  // namespace

void CensusTransform(const cv::Mat& gray, int window_width, int window_height, uint64_t* codes) {
  LFD_REQUIRE(gray.type() == CV_8UC1 && !gray.empty(), "census: expected a non-empty 8-bit single-channel image");
  LFD_REQUIRE(window_width >= 1 && window_height >= 1 && window_width % 2 == 1 && window_height % 2 == 1 &&
                  window_width * window_height > 1 && window_width * window_height - 1 <= 64,
              "census window {}×{}: expected odd sides with 2 to 65 pixels (codes are 64 bit)", window_width,
              window_height);
  const int rx = window_width / 2, ry = window_height / 2;
  cv::Mat padded;
  cv::copyMakeBorder(gray, padded, ry, ry, rx, rx, cv::BORDER_REPLICATE);
  for (int y = 0; y < gray.rows; ++y) {
    uint64_t* row = codes + static_cast<size_t>(y) * gray.cols;
    int x = 0;
#ifdef LFD_CENSUS_SSE2
    x = CensusRowSse2(padded, y, gray.cols, rx, ry, window_width, window_height, row);
#endif
    CensusRowScalar(padded, y, x, gray.cols, rx, ry, window_width, window_height, row);
  }
}

void CensusTransform(const cv::Mat& gray, int window_width, int window_height, CensusImage* out) {
  out->width = gray.cols;
  out->height = gray.rows;
  out->codes.resize(static_cast<size_t>(gray.cols) * gray.rows);
  CensusTransform(gray, window_width, window_height, out->codes.data());
}

#if defined(__x86_64__)
bool HasPopcnt() {
  static const bool has = __builtin_cpu_supports("popcnt");
  return has;
}
#else
bool HasPopcnt() { return false; }
#endif

int HammingDistance(uint64_t a, uint64_t b) {
  return HasPopcnt() ? Popcount64<true>(a ^ b) : Popcount64<false>(a ^ b);
}

}  // namespace lfd
