#include "lfd/util/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

namespace lfd {
namespace {

TEST(ParallelFor, CoversEveryIndexOnceWithFixedChunks) {
  for (int threads : {1, 2, 4}) {
    SetNumThreads(threads);
    std::vector<std::atomic<int>> hits(1000);
    std::atomic<int> bad_chunks{0};
    ParallelFor(1000, 64, [&](int64_t begin, int64_t end, int thread_index) {
      if (begin % 64 != 0 || end - begin > 64) ++bad_chunks;
      if (thread_index < 0 || thread_index >= MaxThreadIndex()) ++bad_chunks;
      for (int64_t i = begin; i < end; ++i) ++hits[i];
    });
    EXPECT_EQ(bad_chunks.load(), 0);
    for (const auto& h : hits) ASSERT_EQ(h.load(), 1) << "threads " << threads;
  }
  SetNumThreads(0);
}

TEST(ParallelFor2D, TilesCoverImageExactly) {
  SetNumThreads(3);
  const int w = 101, h = 37;
  std::vector<std::atomic<int>> hits(w * h);
  ParallelFor2D(w, h, 16, [&](const Tile& t, int) {
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) ++hits[y * w + x];
  });
  for (const auto& v : hits) ASSERT_EQ(v.load(), 1);
  SetNumThreads(0);
  EXPECT_GE(NumThreads(), 1);
}

TEST(ParallelFor, EmptyRangeCallsNothing) {
  bool called = false;
  ParallelFor(0, 8, [&](int64_t, int64_t, int) { called = true; });
  ParallelFor2D(0, 5, 8, [&](const Tile&, int) { called = true; });
  EXPECT_FALSE(called);
}

}  // namespace
}  // namespace lfd
