#pragma once
// One parallel-for over index ranges and image tiles (after pbrt-v4 util/parallel.h), on
// oneTBB. Work is split into fixed chunks whose boundaries do not depend on the thread count,
// so a kernel that writes only its own chunk gives bit-identical results with 1 or N threads.
// Each call gets the index of the worker running it (0 ≤ index < NumThreads()), for
// per-thread scratch.

#include <cstdint>
#include <functional>

namespace lfd {

// Worker threads used by ParallelFor: all hardware threads unless set (the CLI's --threads).
int NumThreads();
// n ≥ 1 sets the count; n == 0 restores the default (all cores).
void SetNumThreads(int n);

// Calls body(begin, end, thread_index) on disjoint chunks [begin, end) covering [0, count),
// each at most `chunk` long.
void ParallelFor(int64_t count, int64_t chunk,
                 const std::function<void(int64_t begin, int64_t end, int thread_index)>& body);

struct Tile {
  int x0 = 0, y0 = 0;  // top-left pixel
  int x1 = 0, y1 = 0;  // one past the bottom-right pixel
};

// Splits a width × height image into tiles of tile_size × tile_size (smaller at the right and
// bottom edges) and calls body(tile, thread_index) on each.
void ParallelFor2D(int width, int height, int tile_size,
                   const std::function<void(const Tile& tile, int thread_index)>& body);

// Lets one thread-index-based scratch array be sized once: the largest thread_index + 1 that
// ParallelFor may pass in this process.
int MaxThreadIndex();

}  // namespace lfd
