#pragma once
// Bilinear sampling of 8-bit BGR images in 1/16-pixel fixed point — the one footprint rule and
// the one sampler of the plain converter (and its SSSE3 gather), the usage masks (which camera
// texels a conversion reads) and the display emulator. Positions follow lfd's image convention
// (pixel centres at +½): a sample at (u, v)/16 reads texels floor(u/16 − ½) and the next,
// horizontally and vertically, weighted by the fractions in 1/16.

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace lfd {

inline constexpr int kSubpixel = 16;

// The top-left texel a sample reads and its fractions (0…15).
struct BilinearFootprint {
  int x0, y0, fx, fy;
};

inline BilinearFootprint LocateBilinear(int u, int v) {
  const int xs = u - kSubpixel / 2, ys = v - kSubpixel / 2;
  // Arithmetic shifts: floor for negative positions too (samples left of the first centre).
  return {xs >> 4, ys >> 4, xs & 15, ys & 15};
}

// The texels a footprint reads in a cols × rows image, clamped at its edges.
struct BilinearTexels {
  int x0, x1, y0, y1;
};

inline BilinearTexels TexelsOf(const BilinearFootprint& f, int cols, int rows) {
  return {std::clamp(f.x0, 0, cols - 1), std::clamp(f.x0 + 1, 0, cols - 1), std::clamp(f.y0, 0, rows - 1),
          std::clamp(f.y0 + 1, 0, rows - 1)};
}

// Colour × 256 (each channel ≤ 255·256) of a sample at (u, v)/16 in a BGR image with rows
// `step` bytes apart; edges clamped.
inline void SampleBilinear(const uint8_t* data, size_t step, int cols, int rows, int u, int v, uint32_t bgr[3]) {
  const BilinearFootprint f = LocateBilinear(u, v);
  const BilinearTexels t = TexelsOf(f, cols, rows);
  const uint8_t* r0 = data + step * static_cast<size_t>(t.y0);
  const uint8_t* r1 = data + step * static_cast<size_t>(t.y1);
  const uint32_t fx = static_cast<uint32_t>(f.fx), fy = static_cast<uint32_t>(f.fy);
  const uint32_t w00 = (16 - fx) * (16 - fy), w01 = fx * (16 - fy), w10 = (16 - fx) * fy, w11 = fx * fy;
  for (int k = 0; k < 3; ++k) {
    bgr[k] = w00 * r0[3 * t.x0 + k] + w01 * r0[3 * t.x1 + k] + w10 * r1[3 * t.x0 + k] + w11 * r1[3 * t.x1 + k];
  }
}

}  // namespace lfd
