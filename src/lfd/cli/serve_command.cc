// lfd serve (docs/api.md)
#include <cstdio>
#include <memory>

#include "lfd/cli/commands.h"
#include "lfd/cli/interrupts.h"
#include "lfd/serve/viewer_server.h"
#include "lfd/util/log.h"

namespace lfd::cli {

void AddServeCommands(CLI::App& app) {
  auto o = std::make_shared<ServeOptions>();
  auto work = std::make_shared<std::string>();
  CLI::App* serve = app.add_subcommand("serve", "The web viewer: walk in front of an emulated display in the browser (docs/api.md)");
  serve->add_option("--host", o->host, "Address to listen on")->capture_default_str();
  serve->add_option("--port", o->port, "Port (0: any free one)")->capture_default_str();
  serve->add_option("--work", *work, "Where jobs write (new, empty or lfd's; default a fresh folder in /tmp)");
  serve->add_option("--view-width", o->view_width, "Width of the emulated views (0: the display's 2D-equivalent size)")->capture_default_str();
  serve->callback([o, work] {
    if (!work->empty()) o->work = *work;
    ViewerServer server(*o);
    server.Bind();
    // SIGINT or SIGTERM stops the server gracefully (interrupts.h); a second one ends lfd.
    ScopedStopOnInterrupt stop_on_interrupt([&server] {
      spdlog::info("serve: interrupted, stopping");
      server.Stop();
    });
    std::printf("lfd serve: http://%s:%d/ (Ctrl-C stops it)\n", o->host.c_str(), server.port());
    std::fflush(stdout);
    server.Serve();
    std::printf("lfd serve: stopped\n");
  });
}

}  // namespace lfd::cli
