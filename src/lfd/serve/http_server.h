#pragma once
// cpp-httplib's Server held to HttpLimits (http_limits.h, docs/api.md "Limits").
//
// cpp-httplib 0.11 (Debian 12) runs each connection on a worker of a fixed pool (max(8, cores
// − 1)) and waits for a keep-alive connection's next request by polling every 11 ms for 5 s; its
// TaskQueue::enqueue sees a closure, not the socket, so no queue alone can refuse or close a
// connection. This class takes over the one virtual step per connection,
// process_and_close_socket: its own keep-alive loop over its own Stream (a blocking poll, woken
// when the server stops; a deadline and a byte budget per request), calling httplib's
// process_request for each request; and its own TaskQueue, which gives each connection a
// worker up to the budget, closes the oldest idle connection for a newcomer beyond it, and
// answers 503 at once when every connection is in the middle of a request.
//
// Include it last (httplib.h's system headers define macros that Eigen's headers trip on).

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "lfd/serve/http_limits.h"

#include <httplib.h>

namespace lfd {

class LimitedHttpServer : public httplib::Server {
 public:
  explicit LimitedHttpServer(const HttpLimits& limits);
  ~LimitedHttpServer() override;

  HttpConnectionCounts connections() const;
  // Until cpp-httplib's listen loop runs (its stop() before then is lost), at most `timeout`;
  // false when it did not start in time.
  bool WaitUntilListening(std::chrono::milliseconds timeout) const;
  // After bind: a listen backlog of SOMAXCONN instead of cpp-httplib's 5, so that a burst of
  // connections (a browser opens six) is not made to retry its SYN a second later.
  void WidenBacklog();

  // For the error handler, given httplib's status: when the request being handled on this
  // thread hit a limit, the status to answer (408, 413) and a message naming the limit; the
  // connection closes after the answer.
  static std::optional<std::pair<int, std::string>> LimitRefusal(const httplib::Request& req, int status);

 private:
  bool process_and_close_socket(socket_t sock) override;

  struct Budget;
  class Queue;
  std::shared_ptr<Budget> budget_;
};

}  // namespace lfd
