#pragma once
// `lfd serve` (docs/api.md): an HTTP server — cpp-httplib, 127.0.0.1 by default — for the web
// viewer in web/ (embedded in the binary: nothing is read from outside the work folder or
// fetched at run time) and its JSON + PNG API: the displays and scenes there are; jobs that
// ray-trace a scene's module images for a display, with their progress; a job's module
// images and depth maps; and the emulated view from any eye, fast enough to follow a slider
// (the module images and the emulator are kept per job; only the eye changes).
//
// Bad parameters — unknown, repeated, malformed or out of range — are HTTP 400 with a JSON error
// naming the parameter, unknown paths 404, a body that is not a form of parameters 415; a job
// writes only under the work folder, in its own folder. No client can hold the server: see
// HttpLimits (connections, timeouts, sizes).

#include <filesystem>
#include <memory>
#include <string>

#include "lfd/serve/http_limits.h"

namespace lfd {

struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                 // 0: any free port (see ViewerServer::port)
  std::filesystem::path work;      // where jobs write; must not hold files lfd did not write
  int view_width = 0;              // emulated views: 0 → the display's 2D-equivalent size
  HttpLimits http;                 // what one client may hold (docs/api.md, "Limits")
  void Check() const;
};

class ViewerServer {
 public:
  explicit ViewerServer(const ServeOptions& options);
  ~ViewerServer();
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  // Binds (InputError naming the address when it cannot), then serves until Stop().
  void Bind();
  void Serve();
  void Stop();  // from any thread (the CLI's signal handler thread)
  int port() const;
  HttpConnectionCounts connections() const;  // what the clients hold now

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lfd
