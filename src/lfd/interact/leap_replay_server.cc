#include "lfd/interact/leap_replay_server.h"

#define ASIO_STANDALONE
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <mutex>
#include <set>
#include <thread>

#include <fmt/format.h>

#include "lfd/util/error.h"

namespace lfd {

void LeapReplayOptions::Check() const {
  LFD_REQUIRE(port >= 0 && port <= 65535, "leap replay: port {} must be 0…65535", port);
  LFD_REQUIRE(std::isfinite(rate_hz) && rate_hz >= 0 && rate_hz <= 100000, "leap replay: rate_hz {} must be 0…100000", rate_hz);
  LFD_REQUIRE(garbage_every >= 0, "leap replay: garbage_every {} must be ≥ 0", garbage_every);
  LFD_REQUIRE(oversized_bytes <= size_t{64} << 20, "leap replay: oversized_bytes {} must be at most 64 MB", oversized_bytes);
}

std::string LeapGarbageMessage(int64_t index, size_t oversized_bytes) {
  switch (index % 9) {
    case 0: return "{\"id\": 1, \"timestamp\": ";  // cut short: not JSON
    case 1: return R"({"id": "seven", "timestamp": 1, "hands": [], "pointables": []})";  // a string id
    case 2:
      return R"({"id": 2, "timestamp": 2, "hands": [{"id": 1, "palmPosition": ["NaN", 0, 0], "palmNormal": [0, -1, 0],)"
             R"( "direction": [0, 0, -1], "palmVelocity": [0, 0, 0]}], "pointables": []})";
    case 3: {  // 5,000 hands
      std::string s = R"({"id": 3, "timestamp": 3, "pointables": [], "hands": [)";
      for (int i = 0; i < 5000; ++i) s += fmt::format("{}{{\"id\": {}}}", i ? "," : "", i);
      return s + "]}";
    }
    case 4:  // 10 MB by default
      return R"({"id": 4, "timestamp": 4, "hands": [], "pointables": [], "pad": ")" + std::string(oversized_bytes, 'x') + "\"}";
    case 5: return R"({"id": 5, "hands": []})";  // no timestamp
    case 6: return std::string("\x00\xff\xfe binary", 10);  // sent as a binary message
    case 7: return "[1, 2, 3]";
    default: return "";
  }
}

using WsServer = websocketpp::server<websocketpp::config::asio>;

struct LeapReplayServer::Impl {
  LeapReplayOptions options;
  std::vector<LeapFrame> frames;
  WsServer server;
  std::thread thread;
  std::unique_ptr<websocketpp::lib::asio::steady_timer> timer;
  std::chrono::steady_clock::time_point next;
  int port = 0;

  mutable std::mutex mutex;
  std::set<websocketpp::connection_hdl, std::owner_less<websocketpp::connection_hdl>> connections;
  std::deque<std::string> received;
  int64_t sent = 0, garbage = 0, position = 0;  // position: frames sent to the stream so far
  bool streaming = false;  // Tick scheduled (at once, or at the first client's connection)

  // Starts the stream now (on the server's thread).
  void Start() {
    if (streaming) return;
    streaming = true;
    next = std::chrono::steady_clock::now();
    Tick();
  }

  // The next frame of the (looped) recording: ids and timestamps keep rising across loops.
  std::string FrameMessage(int64_t n) const {
    const int64_t count = static_cast<int64_t>(frames.size());
    const int64_t loop = n / count;
    LeapFrame f = frames[static_cast<size_t>(n % count)];
    const int64_t span = frames.back().timestamp_us - frames.front().timestamp_us + 10000;
    f.id += loop * (frames.back().id - frames.front().id + 1);
    f.timestamp_us += loop * span;
    return f.ToJson().dump();
  }

  double GapAfter(int64_t n) const {
    if (options.rate_hz > 0) return 1.0 / options.rate_hz;
    const size_t i = static_cast<size_t>(n % static_cast<int64_t>(frames.size()));
    if (i + 1 >= frames.size()) return 0.01;
    return std::clamp((frames[i + 1].timestamp_us - frames[i].timestamp_us) * 1e-6, 0.0, 1.0);
  }

  void Broadcast(const std::string& text, websocketpp::frame::opcode::value op) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& hdl : connections) {
      websocketpp::lib::error_code ec;
      server.send(hdl, text, op, ec);  // a client gone mid-send is dropped by its close handler
    }
  }

  void Tick() {
    const auto now = std::chrono::steady_clock::now();
    while (next <= now) {
      if (!options.loop && position >= static_cast<int64_t>(frames.size())) return;
      const std::string message = FrameMessage(position);
      Broadcast(message, websocketpp::frame::opcode::text);
      {
        std::lock_guard<std::mutex> lock(mutex);
        sent += static_cast<int64_t>(connections.size());
      }
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(GapAfter(position)));
      ++position;
      if (options.garbage_every > 0 && position % options.garbage_every == 0) {
        const int64_t kind = garbage;
        Broadcast(LeapGarbageMessage(kind, options.oversized_bytes), kind % 9 == 6 ? websocketpp::frame::opcode::binary : websocketpp::frame::opcode::text);
        std::lock_guard<std::mutex> lock(mutex);
        ++garbage;
      }
    }
    timer->expires_at(next);
    timer->async_wait([this](const websocketpp::lib::asio::error_code& ec) {
      if (!ec) Tick();
    });
  }
};

LeapReplayServer::LeapReplayServer(std::vector<LeapFrame> frames, const LeapReplayOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  LFD_REQUIRE(!frames.empty(), "leap replay: no frames to serve");
  Impl& m = *impl_;
  m.options = options;
  m.frames = std::move(frames);
  m.server.clear_access_channels(websocketpp::log::alevel::all);
  m.server.clear_error_channels(websocketpp::log::elevel::all);
  m.server.init_asio();
  m.server.set_reuse_addr(true);
  m.server.set_open_handler([&m](websocketpp::connection_hdl hdl) {
    websocketpp::lib::error_code ec;
    m.server.send(hdl, R"({"serviceVersion": "lfd-replay", "version": 6})", websocketpp::frame::opcode::text, ec);
    {
      std::lock_guard<std::mutex> lock(m.mutex);
      m.connections.insert(hdl);
    }
    if (m.options.wait_for_client) m.Start();
  });
  const auto gone = [&m](websocketpp::connection_hdl hdl) {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.connections.erase(hdl);
  };
  m.server.set_close_handler(gone);
  m.server.set_fail_handler(gone);
  m.server.set_message_handler([&m](websocketpp::connection_hdl, WsServer::message_ptr msg) {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.received.push_back(msg->get_payload().substr(0, 1000));
    if (m.received.size() > 100) m.received.pop_front();
  });
  websocketpp::lib::error_code ec;
  const auto address = websocketpp::lib::asio::ip::make_address(options.address, ec);
  LFD_REQUIRE(!ec, "leap replay: address '{}' is not an IP address", options.address);
  m.server.listen(websocketpp::lib::asio::ip::tcp::endpoint(address, static_cast<uint16_t>(options.port)), ec);
  LFD_REQUIRE(!ec, "leap replay: cannot listen on {}:{}: {}", options.address, options.port, ec.message());
  m.port = m.server.get_local_endpoint(ec).port();
  m.server.start_accept(ec);
  LFD_REQUIRE(!ec, "leap replay: cannot accept on port {}: {}", m.port, ec.message());
  m.timer = std::make_unique<websocketpp::lib::asio::steady_timer>(m.server.get_io_service());
  if (!options.wait_for_client) websocketpp::lib::asio::post(m.server.get_io_service(), [&m] { m.Start(); });
  m.thread = std::thread([&m] { m.server.run(); });
}

LeapReplayServer::~LeapReplayServer() {
  Impl& m = *impl_;
  websocketpp::lib::asio::post(m.server.get_io_service(), [&m] {
    websocketpp::lib::error_code ec;
    m.timer->cancel();
    m.server.stop_listening(ec);
    std::set<websocketpp::connection_hdl, std::owner_less<websocketpp::connection_hdl>> open;
    {
      std::lock_guard<std::mutex> lock(m.mutex);
      open = m.connections;
    }
    for (const auto& hdl : open) m.server.close(hdl, websocketpp::close::status::going_away, "service stopping", ec);
    // Clients that do not answer the close are not waited for beyond a moment.
    m.timer->expires_after(std::chrono::milliseconds(300));
    m.timer->async_wait([&m](const websocketpp::lib::asio::error_code&) { m.server.stop(); });
  });
  m.thread.join();
}

int LeapReplayServer::port() const { return impl_->port; }
int64_t LeapReplayServer::frames_sent() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->sent;
}
int64_t LeapReplayServer::garbage_sent() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->garbage;
}
int LeapReplayServer::clients() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return static_cast<int>(impl_->connections.size());
}
std::vector<std::string> LeapReplayServer::received() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return {impl_->received.begin(), impl_->received.end()};
}

}  // namespace lfd
