#include "lfd/cluster/swap_barrier.h"

#include <cstring>
#include <map>
#include <set>
#include <vector>

#include "lfd/cluster/zmq_context.h"
#include "lfd/util/error.h"
#include "lfd/util/log.h"

namespace lfd {
namespace {

// Messages: "ready" + u64 frame + u32 node (node → coordinator), "go" + u64 frame (back).
std::string Ready(uint64_t frame, uint32_t node) {
  std::string m = "ready";
  m.append(reinterpret_cast<const char*>(&frame), 8);
  m.append(reinterpret_cast<const char*>(&node), 4);
  return m;
}

}  // namespace

struct SwapBarrierCoordinator::Impl {
  zmq::socket_t socket{ZmqContext(), zmq::socket_type::router};
  struct Pending {
    std::set<uint32_t> nodes;
    std::vector<std::string> waiting;  // routing ids
    std::chrono::steady_clock::time_point first;
  };
  std::map<uint64_t, Pending> frames;
};

bool SwapBarrierCoordinator::WaitReleased(uint64_t frames, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(released_mutex_);
  return released_changed_.wait_for(lock, timeout, [&] { return released_ >= frames; });
}

SwapBarrierCoordinator::SwapBarrierCoordinator(const std::string& endpoint, int nodes, std::chrono::milliseconds timeout)
    : impl_(std::make_unique<Impl>()) {
  LFD_REQUIRE(nodes >= 1, "swap barrier: {} nodes, expected ≥ 1", nodes);
  try {
    impl_->socket.set(zmq::sockopt::linger, 0);
    impl_->socket.bind(endpoint);
  } catch (const zmq::error_t& e) {
    ThrowInputError("swap barrier {}: {}", endpoint, e.what());
  }
  thread_ = std::thread([this, nodes, timeout] {
    Impl& m = *impl_;
    auto release = [&](std::map<uint64_t, Impl::Pending>::iterator it, bool by_timeout) {
      std::string go = "go";
      go.append(reinterpret_cast<const char*>(&it->first), 8);
      for (const std::string& id : it->second.waiting) {
        m.socket.send(zmq::buffer(id), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
        m.socket.send(zmq::buffer(go), zmq::send_flags::dontwait);
      }
      if (by_timeout) ++timed_out_;
      {
        std::lock_guard<std::mutex> lock(released_mutex_);
        ++released_;
      }
      released_changed_.notify_all();
      return m.frames.erase(it);
    };
    while (!stop_) {
      zmq::pollitem_t item{m.socket.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, std::chrono::milliseconds(5));
      zmq::message_t id, body;
      while (m.socket.recv(id, zmq::recv_flags::dontwait)) {
        if (!id.more() || !m.socket.recv(body, zmq::recv_flags::none)) continue;
        bool extra = body.more();
        while (body.more()) (void)m.socket.recv(body, zmq::recv_flags::none);
        if (extra || body.size() != 17 || std::memcmp(body.data(), "ready", 5) != 0) {
          ++refused_;
          spdlog::error("swap barrier: a message of {} bytes is not \"ready\" + frame + node (ignored)", body.size());
          continue;
        }
        uint64_t frame;
        uint32_t node;
        std::memcpy(&frame, static_cast<const char*>(body.data()) + 5, 8);
        std::memcpy(&node, static_cast<const char*>(body.data()) + 13, 4);
        Impl::Pending& p = m.frames[frame];
        if (p.nodes.empty()) p.first = std::chrono::steady_clock::now();
        p.nodes.insert(node);
        p.waiting.push_back(id.to_string());
        auto it = m.frames.find(frame);
        if (static_cast<int>(p.nodes.size()) >= nodes) {
          // Older frames still pending were abandoned by their nodes: let them go too.
          auto older = m.frames.begin();
          while (older != it) older = release(older, true);
          release(it, false);
        }
      }
      const auto now = std::chrono::steady_clock::now();
      for (auto it = m.frames.begin(); it != m.frames.end();) {
        it = now - it->second.first >= timeout ? release(it, true) : std::next(it);
      }
    }
  });
}

SwapBarrierCoordinator::~SwapBarrierCoordinator() {
  stop_ = true;
  thread_.join();
}

struct SwapBarrier::Impl {
  zmq::socket_t socket{ZmqContext(), zmq::socket_type::dealer};
  uint32_t node = 0;
};

SwapBarrier::SwapBarrier(const std::string& endpoint, int node) : impl_(std::make_unique<Impl>()) {
  LFD_REQUIRE(node >= 0, "swap barrier: node {} must be ≥ 0", node);
  impl_->node = static_cast<uint32_t>(node);
  try {
    impl_->socket.set(zmq::sockopt::linger, 0);
    impl_->socket.connect(endpoint);
  } catch (const zmq::error_t& e) {
    ThrowInputError("swap barrier {}: {}", endpoint, e.what());
  }
}

SwapBarrier::~SwapBarrier() = default;

bool SwapBarrier::Wait(uint64_t frame, std::chrono::milliseconds timeout) {
  const std::string ready = Ready(frame, impl_->node);
  if (!impl_->socket.send(zmq::buffer(ready), zmq::send_flags::dontwait)) {
    ++timeouts_;
    return false;
  }
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
    if (left.count() < 0) break;
    zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, left) == 0) break;
    zmq::message_t go;
    if (!impl_->socket.recv(go, zmq::recv_flags::dontwait)) continue;
    uint64_t released = 0;
    if (go.size() == 10 && std::memcmp(go.data(), "go", 2) == 0) std::memcpy(&released, static_cast<const char*>(go.data()) + 2, 8);
    if (released >= frame) return true;  // a late go for an older frame is passed over
  }
  ++timeouts_;
  return false;
}

}  // namespace lfd
