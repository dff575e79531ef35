#include "lfd/util/parallel.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "lfd/util/check.h"

namespace lfd {
namespace {

int HardwareThreads() { return std::max(1u, std::thread::hardware_concurrency()); }

std::atomic<int> g_num_threads{0};  // 0: all hardware threads

std::mutex g_arena_mutex;
std::unique_ptr<tbb::task_arena> g_arena;
int g_arena_threads = 0;

tbb::task_arena& Arena() {
  std::lock_guard<std::mutex> lock(g_arena_mutex);
  const int n = NumThreads();
  if (!g_arena || g_arena_threads != n) {
    g_arena = std::make_unique<tbb::task_arena>(n);
    g_arena_threads = n;
  }
  return *g_arena;
}

}  // namespace

int NumThreads() {
  const int n = g_num_threads.load();
  return n > 0 ? n : HardwareThreads();
}

void SetNumThreads(int n) {
  LFD_CHECK_GE(n, 0);
  g_num_threads.store(n);
}

int MaxThreadIndex() { return std::max(NumThreads(), HardwareThreads()) + 1; }

void ParallelFor(int64_t count, int64_t chunk,
                 const std::function<void(int64_t, int64_t, int)>& body) {
  LFD_CHECK_GT(chunk, 0);
  if (count <= 0) return;
  const int64_t num_chunks = (count + chunk - 1) / chunk;
  auto run_chunk = [&](int64_t c, int thread_index) {
    const int64_t begin = c * chunk;
    body(begin, std::min(count, begin + chunk), thread_index);
  };
  if (NumThreads() == 1 || num_chunks == 1) {
    for (int64_t c = 0; c < num_chunks; ++c) run_chunk(c, 0);
    return;
  }
  tbb::task_arena& arena = Arena();
  arena.execute([&] {
    // simple_partitioner with grain 1: one task per chunk, so chunk boundaries are fixed.
    tbb::parallel_for(
        tbb::blocked_range<int64_t>(0, num_chunks, 1),
        [&](const tbb::blocked_range<int64_t>& r) {
          const int thread_index = std::max(0, tbb::this_task_arena::current_thread_index());
          for (int64_t c = r.begin(); c < r.end(); ++c) run_chunk(c, thread_index);
        },
        tbb::simple_partitioner());
  });
}

void ParallelFor2D(int width, int height, int tile_size,
                   const std::function<void(const Tile&, int)>& body) {
  LFD_CHECK_GT(tile_size, 0);
  if (width <= 0 || height <= 0) return;
  const int tiles_x = (width + tile_size - 1) / tile_size;
  const int tiles_y = (height + tile_size - 1) / tile_size;
  ParallelFor(int64_t{tiles_x} * tiles_y, 1, [&](int64_t begin, int64_t end, int thread_index) {
    for (int64_t t = begin; t < end; ++t) {
      Tile tile;
      tile.x0 = static_cast<int>(t % tiles_x) * tile_size;
      tile.y0 = static_cast<int>(t / tiles_x) * tile_size;
      tile.x1 = std::min(width, tile.x0 + tile_size);
      tile.y1 = std::min(height, tile.y0 + tile_size);
      body(tile, thread_index);
    }
  });
}

}  // namespace lfd
