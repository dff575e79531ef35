#pragma once
// How much of `lfd serve` one client may hold (docs/api.md, "Limits"): connections, the time a
// connection may wait for a request or for the rest of one, and a request's size. Without them
// a client that connects and sends nothing holds one of cpp-httplib's eight worker threads for
// its 5 s keep-alive wait (50 such connections made the next GET wait 7 s), one that trickles
// its headers holds it for as long as it likes, and a chunked body grows without bound.

#include <cstddef>
#include <cstdint>

namespace lfd {

struct HttpLimits {
  // Connections open at once, each with its own worker thread (made as needed). A newcomer
  // beyond them closes the oldest connection that is waiting for a request; when every one is
  // in the middle of a request, the newcomer is answered 503 and closed at once.
  int max_connections = 64;
  int idle_ms = 5000;       // a connection waiting for its first or next request, then closed
  int request_ms = 10000;   // from a request's first byte to its last (line, headers, body): else 408
  int read_ms = 5000;       // one wait for the client's next bytes, within request_ms
  int write_ms = 5000;      // one wait for the client to take the answer's next bytes
  int keep_alive_requests = 100;  // requests on one connection before the server closes it
  // The request line and headers together (beyond: 413), and a body: the API takes parameters
  // only, so a body is a form of them (cpp-httplib takes at most 8192 bytes of a form).
  std::size_t max_header_bytes = 64 * 1024;
  std::size_t max_body_bytes = 8192;
  // A declared Content-Length beyond max_body_bytes but within this is read and dropped, so
  // that the client, still sending, reads the 413 instead of a reset connection; beyond it
  // the connection is closed after the 413.
  std::size_t max_drained_bytes = 64 * 1024 * 1024;
  void Check() const;  // InputError naming the limit out of range
};

struct HttpConnectionCounts {
  int open = 0;           // accepted and not yet closed (waiting for a worker, idle or serving)
  int idle = 0;           // … of which waiting for a request
  int busy = 0;           // … of which in the middle of one
  int64_t accepted = 0;   // since the server started, every connection taken (beyond `refused`)
  int64_t refused = 0;    // answered 503 at once: every connection was in the middle of a request
  int64_t reclaimed = 0;  // idle connections closed to make room for a newcomer
};

}  // namespace lfd
