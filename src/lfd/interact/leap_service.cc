#include "lfd/interact/leap_service.h"

#define ASIO_STANDALONE
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "lfd/util/error.h"

namespace lfd {

void LeapServiceOptions::Check() const {
  LFD_REQUIRE(url.rfind("ws://", 0) == 0, "leap service: url '{}' must start with ws://", url);
  LFD_REQUIRE(std::isfinite(reconnect_min_s) && std::isfinite(reconnect_max_s) && reconnect_min_s > 0 &&
                  reconnect_max_s >= reconnect_min_s && reconnect_max_s <= 600,
              "leap service: expected 0 < reconnect_min_s ≤ reconnect_max_s ≤ 600 (got {} and {})", reconnect_min_s,
              reconnect_max_s);
  LFD_REQUIRE(queue_frames >= 1 && queue_frames <= (size_t{1} << 20), "leap service: queue_frames {} must be 1…2^20", queue_frames);
  LFD_REQUIRE(max_transport_message_bytes >= limits.max_message_bytes,
              "leap service: max_transport_message_bytes must be at least limits.max_message_bytes");
}

using WsClient = websocketpp::client<websocketpp::config::asio_client>;

struct LeapServiceClient::Impl {
  LeapServiceOptions options;
  WsClient client;
  std::thread thread;
  websocketpp::connection_hdl connection;
  double backoff_s = 0.0;
  bool stopping = false;  // on the client's thread only

  mutable std::mutex mutex;
  mutable std::condition_variable received;
  std::deque<LeapFrame> queue;
  LeapServiceStats stats;

  void Log(const std::string& what) {
    // Every malformed message is counted; the log says the first ten and then every 1000th.
    const int64_t n = stats.malformed;
    if (n <= 10 || n % 1000 == 0) spdlog::warn("leap service {}: {} (malformed message {})", options.url, what, n);
  }

  void OnMessage(const std::string& payload) {
    std::optional<LeapFrame> frame;
    std::string error;
    try {
      frame = ParseLeapMessage(payload, options.limits);
    } catch (const InputError& e) {
      error = e.what();
    }
    std::lock_guard<std::mutex> lock(mutex);
    ++stats.messages;
    if (!error.empty()) {
      ++stats.malformed;
      stats.last_error = error;
      Log(error);
      return;
    }
    if (!frame) {
      // The greeting ({"version": 6, "serviceVersion": …}) or an event.
      try {
        const nlohmann::json j = nlohmann::json::parse(payload);
        if (j.contains("version") && j["version"].is_number_integer()) stats.protocol_version = j["version"].get<int>();
        if (j.contains("serviceVersion") && j["serviceVersion"].is_string()) stats.service_version = j["serviceVersion"].get<std::string>();
      } catch (const nlohmann::json::exception&) {
      }
      return;
    }
    ++stats.frames;
    queue.push_back(std::move(*frame));
    while (queue.size() > options.queue_frames) {
      queue.pop_front();
      ++stats.dropped;
    }
    received.notify_all();
  }

  void Connect() {
    if (stopping) return;
    websocketpp::lib::error_code ec;
    WsClient::connection_ptr con = client.get_connection(options.url, ec);
    if (ec) {
      // A URL that cannot be used will not get better by retrying.
      std::lock_guard<std::mutex> lock(mutex);
      stats.last_error = "cannot connect to " + options.url + ": " + ec.message();
      spdlog::error("leap service: {}", stats.last_error);
      return;
    }
    con->set_max_message_size(options.max_transport_message_bytes);
    con->set_open_handshake_timeout(2000);
    con->set_close_handshake_timeout(500);
    connection = con->get_handle();
    client.connect(con);
  }

  void Retry(const std::string& why, bool was_connected) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (was_connected) {
        ++stats.disconnects;
        stats.connected = false;
      } else {
        ++stats.failed_connects;
      }
      stats.last_error = why;
    }
    if (stopping) return;
    backoff_s = backoff_s == 0.0 ? options.reconnect_min_s : std::min(2 * backoff_s, options.reconnect_max_s);
    if (was_connected) spdlog::info("leap service {}: {}; reconnecting in {:.2f} s", options.url, why, backoff_s);
    client.set_timer(static_cast<long>(std::lround(backoff_s * 1000)), [this](const websocketpp::lib::error_code& ec) {
      if (!ec) Connect();
    });
  }

  void OnOpen(websocketpp::connection_hdl hdl) {
    backoff_s = 0.0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.connects;
      stats.connected = true;
    }
    websocketpp::lib::error_code ec;
    if (options.background) client.send(hdl, R"({"background": true})", websocketpp::frame::opcode::text, ec);
    if (options.focused) client.send(hdl, R"({"focused": true})", websocketpp::frame::opcode::text, ec);
    client.send(hdl, R"({"enableGestures": false})", websocketpp::frame::opcode::text, ec);
  }
};

LeapServiceClient::LeapServiceClient(const LeapServiceOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  Impl& m = *impl_;
  m.options = options;
  m.client.clear_access_channels(websocketpp::log::alevel::all);
  m.client.clear_error_channels(websocketpp::log::elevel::all);
  m.client.init_asio();
  m.client.start_perpetual();
  m.client.set_open_handler([&m](websocketpp::connection_hdl hdl) { m.OnOpen(hdl); });
  m.client.set_message_handler([&m](websocketpp::connection_hdl, WsClient::message_ptr msg) {
    if (msg->get_opcode() == websocketpp::frame::opcode::text) {
      m.OnMessage(msg->get_payload());
    } else {
      std::lock_guard<std::mutex> lock(m.mutex);
      ++m.stats.messages;
      ++m.stats.malformed;
      m.stats.last_error = "a binary message; expected JSON text";
      m.Log(m.stats.last_error);
    }
  });
  m.client.set_fail_handler([&m](websocketpp::connection_hdl hdl) {
    const WsClient::connection_ptr con = m.client.get_con_from_hdl(hdl);
    m.Retry("cannot connect: " + con->get_ec().message(), false);
  });
  m.client.set_close_handler([&m](websocketpp::connection_hdl hdl) {
    const WsClient::connection_ptr con = m.client.get_con_from_hdl(hdl);
    m.Retry("the service closed the connection (" + std::to_string(con->get_remote_close_code()) + " " +
                con->get_remote_close_reason() + ", " + con->get_ec().message() + ")",
            true);
  });
  m.Connect();
  m.thread = std::thread([&m] { m.client.run(); });
}

LeapServiceClient::~LeapServiceClient() {
  Impl& m = *impl_;
  websocketpp::lib::asio::post(m.client.get_io_service(), [&m] {
    m.stopping = true;
    m.client.stop_perpetual();
    websocketpp::lib::error_code ec;
    m.client.close(m.connection, websocketpp::close::status::going_away, "client closing", ec);
    if (ec) m.client.stop();  // not connected: nothing to close, end the loop now
  });
  m.thread.join();  // a peer that never answers the close is given up on after 0.5 s (Connect)
}

size_t LeapServiceClient::TakeFrames(std::vector<LeapFrame>* out) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const size_t n = impl_->queue.size();
  for (LeapFrame& f : impl_->queue) out->push_back(std::move(f));
  impl_->queue.clear();
  return n;
}

std::optional<LeapFrame> LeapServiceClient::TakeNewest() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->queue.empty()) return std::nullopt;
  LeapFrame f = std::move(impl_->queue.back());
  impl_->queue.clear();
  return f;
}

bool LeapServiceClient::WaitForFrames(int64_t frames, double timeout_s) const {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  return impl_->received.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return impl_->stats.frames >= frames; });
}

LeapServiceStats LeapServiceClient::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

}  // namespace lfd
