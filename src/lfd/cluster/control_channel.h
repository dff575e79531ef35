#pragma once
// The control channel (docs/cluster.md): ZeroMQ REQ/REP beside the frame stream. A node asks
// the front end for the configuration it renders with — the display, the rig and its placement
// — so it needs no files of its own, and reports its health. The server answers every request,
// a malformed one with {"ok": false, "error": …}, and never stops for a bad client.

#include <chrono>
#include <map>
#include <string>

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
  const std::map<int, nlohmann::json>& health() const { return health_; }
  uint64_t refused() const { return refused_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  nlohmann::json configuration_;
  std::map<int, nlohmann::json> health_;
  uint64_t refused_ = 0;
};

// One request, one reply; InputError naming the endpoint on timeout or an error reply.
nlohmann::json ControlRequest(const std::string& endpoint, const nlohmann::json& request,
                              std::chrono::milliseconds timeout);

}  // namespace lfd
