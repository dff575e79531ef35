#pragma once
// The control channel (docs/cluster.md): ZeroMQ REQ/REP beside the frame stream. A node joins
// ({"type": "join", "node": K}: the front end counts it and sends the node's stream a keyframe
// next) and gets the configuration it renders with — the display, the rig and its placement —
// so it needs no files of its own; then it sends heartbeats with its health. The server
// answers every request, a malformed one with {"ok": false, "error": …}, and never stops for a
// bad client.

#include <atomic>
#include <chrono>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace lfd {

class ControlServer {
 public:
  // Binds `endpoint` (tcp:// or ipc://); `configuration` is what "config" requests get.
  ControlServer(const std::string& endpoint, nlohmann::json configuration);
  ~ControlServer();
  // Answers the requests that arrive within `timeout` (at most `max_requests`); returns how
  // many it answered.
  int Serve(std::chrono::milliseconds timeout, int max_requests = 64);
  // The last health report of each node ({"type": "health", "node": K, …}).
  std::map<int, nlohmann::json> health() const;
  // The nodes that joined since the last call, in order.
  std::vector<int> TakeJoins();
  // Distinct nodes heard from (joined, or heartbeating to a front end that restarted).
  int joined() const { return static_cast<int>(heard_.size()); }
  // Per node heard from: joins, heartbeats, the last report and its age; alive while its last
  // word is younger than `alive_within`.
  nlohmann::json NodesJson(std::chrono::milliseconds alive_within) const;
  uint64_t refused() const { return refused_; }

 private:
  struct Impl;
  struct Heard {
    uint64_t joins = 0, heartbeats = 0;
    std::chrono::steady_clock::time_point last;
    nlohmann::json health;  // the last health report; null before the first
  };
  std::unique_ptr<Impl> impl_;
  nlohmann::json configuration_;
  std::map<int, Heard> heard_;
  std::vector<int> pending_joins_;
  uint64_t refused_ = 0;
};

// A node's heartbeats: a thread that sends {"type": "health", "node": K, …status} every
// `period` (each request with a timeout of one period, so a dead front end costs nothing but
// a count of failures) until destroyed.
class Heartbeat {
 public:
  Heartbeat(std::string endpoint, int node, std::chrono::milliseconds period);
  ~Heartbeat();
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;
  // What the next heartbeats carry (counts, rates).
  void Update(nlohmann::json status);
  uint64_t sent() const { return sent_; }
  uint64_t unanswered() const { return unanswered_; }

 private:
  struct State;
  std::unique_ptr<State> state_;
  std::atomic<uint64_t> sent_{0}, unanswered_{0};
  std::thread thread_;
};

// One request, one reply; InputError naming the endpoint on timeout or an error reply.
nlohmann::json ControlRequest(const std::string& endpoint, const nlohmann::json& request,
                              std::chrono::milliseconds timeout);

}  // namespace lfd
