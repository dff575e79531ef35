#include "lfd/cluster/control_channel.h"

#include <condition_variable>
#include <memory>
#include <mutex>

#include "lfd/cluster/zmq_context.h"
#include "lfd/util/error.h"
#include "lfd/util/log.h"

namespace lfd {

struct ControlServer::Impl {
  zmq::socket_t socket{ZmqContext(), zmq::socket_type::rep};
};

ControlServer::ControlServer(const std::string& endpoint, nlohmann::json configuration)
    : impl_(std::make_unique<Impl>()), configuration_(std::move(configuration)) {
  try {
    impl_->socket.set(zmq::sockopt::linger, 0);
    impl_->socket.bind(endpoint);
  } catch (const zmq::error_t& e) {
    ThrowInputError("control server {}: {}", endpoint, e.what());
  }
}

ControlServer::~ControlServer() = default;

int ControlServer::Serve(std::chrono::milliseconds timeout, int max_requests) {
  int answered = 0;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (answered < max_requests) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, std::max(left, std::chrono::milliseconds(0))) == 0) break;
    zmq::message_t request;
    if (!impl_->socket.recv(request, zmq::recv_flags::dontwait)) break;
    while (request.more()) {  // a REP must read the whole request before it may reply
      zmq::message_t rest;
      if (!impl_->socket.recv(rest, zmq::recv_flags::none)) break;
      request.rebuild(0);
      if (!rest.more()) break;
    }
    nlohmann::json reply;
    try {
      const nlohmann::json r = nlohmann::json::parse(request.to_string_view());
      if (!r.is_object() || !r.contains("type") || !r["type"].is_string()) {
        ThrowInputError("control request: expected an object with a string \"type\"");
      }
      const std::string type = r["type"];
      auto node_of = [&] {
        if (!r.contains("node") || !r["node"].is_number_integer() || r["node"].get<int64_t>() < 0 ||
            r["node"].get<int64_t>() > 65535) {
          ThrowInputError("control request {}: expected an integer \"node\" within 0…65535", type);
        }
        return r["node"].get<int>();
      };
      if (type == "config") {
        reply = {{"ok", true}, {"configuration", configuration_}};
      } else if (type == "join") {
        const int node = node_of();
        Heard& h = heard_[node];
        ++h.joins;
        h.last = std::chrono::steady_clock::now();
        pending_joins_.push_back(node);
        reply = {{"ok", true}, {"configuration", configuration_}};
      } else if (type == "health") {
        const int node = node_of();
        Heard& h = heard_[node];
        h.health = r;
        ++h.heartbeats;
        h.last = std::chrono::steady_clock::now();
        reply = {{"ok", true}};
      } else {
        ThrowInputError("control request: unknown type \"{}\", expected config, join or health", type);
      }
    } catch (const std::exception& e) {  // a parse error or a refused request: answered, counted
      ++refused_;
      reply = {{"ok", false}, {"error", e.what()}};
      spdlog::error("{} (still serving)", e.what());
    }
    impl_->socket.send(zmq::buffer(reply.dump()), zmq::send_flags::none);
    ++answered;
  }
  return answered;
}

std::map<int, nlohmann::json> ControlServer::health() const {
  std::map<int, nlohmann::json> out;
  for (const auto& [node, h] : heard_) {
    if (!h.health.is_null()) out[node] = h.health;
  }
  return out;
}

std::vector<int> ControlServer::TakeJoins() {
  std::vector<int> out;
  out.swap(pending_joins_);
  return out;
}

nlohmann::json ControlServer::NodesJson(std::chrono::milliseconds alive_within) const {
  const auto now = std::chrono::steady_clock::now();
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [node, h] : heard_) {
    const double age_ms = std::chrono::duration<double, std::milli>(now - h.last).count();
    nlohmann::json j = {{"node", node},
                        {"joins", h.joins},
                        {"heartbeats", h.heartbeats},
                        {"last_heard_ms_ago", age_ms},
                        {"alive", age_ms <= static_cast<double>(alive_within.count())}};
    if (!h.health.is_null()) j["health"] = h.health;
    out.push_back(j);
  }
  return out;
}

struct Heartbeat::State {
  std::mutex mutex;
  std::condition_variable wake;
  bool stop = false;
  nlohmann::json status = nlohmann::json::object();
};

Heartbeat::Heartbeat(std::string endpoint, int node, std::chrono::milliseconds period)
    : state_(std::make_unique<State>()) {
  LFD_REQUIRE(period.count() >= 1, "heartbeat: period {} ms must be ≥ 1", period.count());
  thread_ = std::thread([this, endpoint = std::move(endpoint), node, period] {
    std::unique_lock<std::mutex> lock(state_->mutex);
    while (!state_->stop) {
      nlohmann::json request = state_->status;
      request["type"] = "health";
      request["node"] = node;
      lock.unlock();
      try {
        ControlRequest(endpoint, request, period);
        ++sent_;
      } catch (const InputError&) {
        ++unanswered_;  // the front end is away (restarting); the next beat tries again
      }
      lock.lock();
      state_->wake.wait_for(lock, period, [&] { return state_->stop; });
    }
  });
}

Heartbeat::~Heartbeat() {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->stop = true;
  }
  state_->wake.notify_all();
  thread_.join();
}

void Heartbeat::Update(nlohmann::json status) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->status = std::move(status);
}

nlohmann::json ControlRequest(const std::string& endpoint, const nlohmann::json& request,
                              std::chrono::milliseconds timeout) {
  zmq::socket_t socket(ZmqContext(), zmq::socket_type::req);
  socket.set(zmq::sockopt::linger, 0);
  try {
    socket.connect(endpoint);
  } catch (const zmq::error_t& e) {
    ThrowInputError("control channel {}: {}", endpoint, e.what());
  }
  socket.send(zmq::buffer(request.dump()), zmq::send_flags::none);
  zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
  if (zmq::poll(&item, 1, timeout) == 0) {
    ThrowInputError("control channel {}: no reply within {} ms", endpoint, timeout.count());
  }
  zmq::message_t reply;
  (void)socket.recv(reply, zmq::recv_flags::none);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(reply.to_string_view());
  } catch (const nlohmann::json::exception&) {
    ThrowInputError("control channel {}: the reply is not JSON", endpoint);
  }
  if (!j.is_object() || !j.value("ok", false)) {
    ThrowInputError("control channel {}: {}", endpoint,
                    j.is_object() && j.contains("error") ? j["error"].dump() : std::string("malformed reply"));
  }
  return j;
}

}  // namespace lfd
