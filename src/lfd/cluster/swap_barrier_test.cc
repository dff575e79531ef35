#include "lfd/cluster/swap_barrier.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <thread>
#include <vector>

#include <zmq.hpp>

#include "lfd/cluster/transport_testing.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

// Three nodes that take 0, 15 and 30 ms to render each frame present every frame together:
// without the barrier node 2 would present frame f 30·(f + 1) ms after node 0 (30 ms at the
// first frame, 360 ms at the last); with it they are apart only by how fast the machine wakes
// three threads — a few milliseconds, more on a loaded machine (15 ms was seen beside two busy
// loops on two cores), so the bound is one frame of the slowest node.
TEST(SwapBarrier, NodesPresentEachFrameTogether) {
  const std::string endpoint = lfd::testing::IpcEndpoint("barrier");
  SwapBarrierCoordinator coordinator(endpoint, 3, milliseconds(500));
  const int frames = 12;
  std::vector<std::vector<Clock::time_point>> presented(3, std::vector<Clock::time_point>(frames));
  std::vector<std::thread> nodes;
  for (int k = 0; k < 3; ++k) {
    nodes.emplace_back([&, k] {
      SwapBarrier barrier(endpoint, k);
      for (int f = 0; f < frames; ++f) {
        std::this_thread::sleep_for(milliseconds(15 * k));  // rendering
        EXPECT_TRUE(barrier.Wait(static_cast<uint64_t>(f), milliseconds(2000))) << "node " << k << " frame " << f;
        presented[static_cast<size_t>(k)][static_cast<size_t>(f)] = Clock::now();
      }
    });
  }
  for (std::thread& t : nodes) t.join();
  std::vector<double> spread_ms;
  for (int f = 0; f < frames; ++f) {
    const auto [lo, hi] = std::minmax({presented[0][f], presented[1][f], presented[2][f]});
    spread_ms.push_back(std::chrono::duration<double, std::milli>(hi - lo).count());
    EXPECT_LT(spread_ms.back(), 30.0) << "frame " << f << ": without the barrier the nodes would be " << 30 * (f + 1) << " ms apart";
  }
  std::sort(spread_ms.begin(), spread_ms.end());
  std::printf("nodes apart by %.1f ms (median), %.1f ms (worst)\n", spread_ms[spread_ms.size() / 2], spread_ms.back());
  // The coordinator counts a release after sending it, so the nodes may see the last one first:
  // wait for its count instead of reading it at once.
  EXPECT_TRUE(coordinator.WaitReleased(static_cast<uint64_t>(frames), std::chrono::seconds(10)));
  EXPECT_EQ(coordinator.released(), static_cast<uint64_t>(frames));
  EXPECT_EQ(coordinator.timed_out(), 0u);
}

// A node that dies delays the others by the coordinator's timeout, never stops them; garbage
// is refused and the barrier goes on.
TEST(SwapBarrier, ADeadNodeOrGarbageDoesNotStopTheOthers) {
  const std::string endpoint = lfd::testing::IpcEndpoint("barrier-dead");
  SwapBarrierCoordinator coordinator(endpoint, 2, milliseconds(40));
  {
    zmq::context_t ctx(1);
    zmq::socket_t raw(ctx, zmq::socket_type::dealer);
    raw.set(zmq::sockopt::linger, 1000);
    raw.connect(endpoint);
    raw.send(zmq::str_buffer("reboot please"), zmq::send_flags::none);
  }
  {
    SwapBarrier dies(endpoint, 1);
    dies.Wait(0, milliseconds(100));  // says ready for frame 0 (released by the timeout), then dies
  }
  SwapBarrier alive(endpoint, 0);
  const auto start = Clock::now();
  for (uint64_t f = 1; f <= 5; ++f) EXPECT_TRUE(alive.Wait(f, milliseconds(1000))) << f;
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  EXPECT_LT(ms, 5 * 40 + 150.0);
  EXPECT_GE(coordinator.timed_out(), 5u);
  // The garbage was sent first, but the coordinator's thread counts it in its own time: wait
  // for the count (60 s at most), not for a while.
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (coordinator.refused() == 0 && Clock::now() < deadline) std::this_thread::sleep_for(milliseconds(10));
  EXPECT_EQ(coordinator.refused(), 1u);
}

TEST(SwapBarrier, NoCoordinatorIsATimeoutAndTheNodePresentsAnyway) {
  SwapBarrier lonely(lfd::testing::IpcEndpoint("barrier-nobody"), 0);
  EXPECT_FALSE(lonely.Wait(0, milliseconds(50)));
  EXPECT_EQ(lonely.timeouts(), 1u);
}

}  // namespace
}  // namespace lfd
