#pragma once
// The swap barrier (docs/cluster.md "Swap barrier"): all nodes present frame i together, as a
// cluster of projector nodes must, or the display shows a tear between modules of different
// frames. Each node, with its frame rendered, tells the coordinator "ready i" and presents
// when the coordinator says "go i": once every expected node is ready for i, or `timeout`
// after the first was — a dead or slow node delays the others by at most that, never stops
// them. ZeroMQ ROUTER (coordinator) / DEALER (node) on one endpoint.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace lfd {

class SwapBarrierCoordinator {
 public:
  // Binds `endpoint` (tcp:// or ipc://) and coordinates `nodes` nodes on a thread of its own.
  SwapBarrierCoordinator(const std::string& endpoint, int nodes, std::chrono::milliseconds timeout);
  ~SwapBarrierCoordinator();
  SwapBarrierCoordinator(const SwapBarrierCoordinator&) = delete;
  SwapBarrierCoordinator& operator=(const SwapBarrierCoordinator&) = delete;
  uint64_t released() const { return released_; }  // frames released
  uint64_t timed_out() const { return timed_out_; }  // of them, released by the timeout
  uint64_t refused() const { return refused_; }      // malformed messages (logged, ignored)
  // Until `frames` frames are released (counted after their go is sent), at most `timeout`;
  // whether they were.
  bool WaitReleased(uint64_t frames, std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<uint64_t> released_{0}, timed_out_{0}, refused_{0};
  mutable std::mutex released_mutex_;
  mutable std::condition_variable released_changed_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class SwapBarrier {
 public:
  SwapBarrier(const std::string& endpoint, int node);
  ~SwapBarrier();
  // Says ready for `frame` and waits for its go; false (counted in timeouts()) when none came
  // within `timeout`: the node presents anyway.
  bool Wait(uint64_t frame, std::chrono::milliseconds timeout);
  uint64_t timeouts() const { return timeouts_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint64_t timeouts_ = 0;
};

}  // namespace lfd
