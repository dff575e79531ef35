#pragma once
// cpp-httplib's Server held to HttpLimits (http_limits.h, docs/api.md "Limits").
//
// cpp-httplib 0.11 (Debian 12) runs each connection on a worker of a fixed pool of eight and
// waits for a keep-alive connection's next request by polling every 11 ms for 5 s; its
// TaskQueue::enqueue sees a closure, not the socket, so no queue alone can refuse or close a
// connection. This class takes over the one virtual step per connection,
// process_and_close_socket: its own keep-alive loop over its own Stream (a blocking poll, woken
// when the server stops; a deadline and a byte budget per request), calling httplib's
// process_request for each request; and its own TaskQueue, which gives each connection a
// worker up to the budget, closes the oldest idle connection for a newcomer beyond it, and
// answers 503 at once when none is idle.
//
// Include it last (httplib.h's system headers define macros that Eigen's headers trip on).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "lfd/serve/http_limits.h"

#include <httplib.h>

namespace lfd {

// What went wrong with the request being handled on this thread, for the error handler's
// message (cpp-httplib itself only says 400 or 413).
struct HttpRequestTrouble {
  bool headers_too_large = false;  // line and headers past max_header_bytes
  bool body_too_large = false;     // a body past max_body_bytes (chunked, or without a length)
  bool timed_out = false;          // not whole within request_ms, or a read waited read_ms
};

class LimitedHttpServer : public httplib::Server {
 public:
  explicit LimitedHttpServer(const HttpLimits& limits);
  ~LimitedHttpServer() override;

  const HttpLimits& limits() const;
  HttpConnectionCounts connections() const;
  // After bind: a listen backlog of SOMAXCONN instead of cpp-httplib's 5, so that a burst of
  // connections (a browser opens six) is not made to retry its SYN a second later.
  void WidenBacklog();

  // The request being handled on this thread (from its handlers or the error handler).
  static HttpRequestTrouble ThisRequestsTrouble();
  // Closes the connection once the answer to this request is written (its body was not read).
  static void CloseAfterThisRequest();
  // For the error handler, given httplib's status: when the request hit a limit, the status
  // to answer (408, 413) and a message naming the limit; the connection closes after it.
  static std::optional<std::pair<int, std::string>> LimitRefusal(const httplib::Request& req, int status);

 private:
  bool process_and_close_socket(socket_t sock) override;

  struct Budget;
  class Queue;
  std::shared_ptr<Budget> budget_;
};

}  // namespace lfd
