#pragma once
// Census descriptors (Zabih & Woodfill 1994; the matching cost of Marton et al., thesis 4.5.2):
// each pixel's code has one bit per neighbour in a window, set where the neighbour is darker
// than the centre. Codes are 64 bit, so a window holds at most 65 pixels (w·h − 1 ≤ 64 bits).
// Matching compares codes by Hamming distance: robust to gain and bias between cameras.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace lfd {

// Codes of a w × h image, row-major.
struct CensusImage {
  int width = 0, height = 0;
  std::vector<uint64_t> codes;
  uint64_t at(int x, int y) const { return codes[static_cast<size_t>(y) * width + x]; }
};

// The census transform of an 8-bit single-channel image with an odd window_width ×
// window_height window (borders replicated). Bit k is the k-th window pixel in row-major
// order, skipping the centre. InputError when the window is even, empty or over 64 bits.
void CensusTransform(const cv::Mat& gray, int window_width, int window_height, CensusImage* out);
// The same into `codes` (gray.cols × gray.rows, row-major), e.g. a slice of a larger buffer.
void CensusTransform(const cv::Mat& gray, int window_width, int window_height, uint64_t* codes);

// Hamming distance of two codes; uses the POPCNT instruction where the CPU has it (checked
// once at run time: lfd's baseline is plain x86-64).
int HammingDistance(uint64_t a, uint64_t b);
bool HasPopcnt();

// Population count: with kHardware the POPCNT instruction (only where HasPopcnt()), else the
// compiler's portable form. Hot loops are instantiated for both and chosen once per call.
template <bool kHardware>
inline int Popcount64(uint64_t x) {
#if defined(__x86_64__)
  if constexpr (kHardware) {
    uint64_t r;
    asm("popcntq %1, %0" : "=r"(r) : "rm"(x) : "cc");
    return static_cast<int>(r);
  }
#endif
  return __builtin_popcountll(x);
}

}  // namespace lfd
