// lfd serve (docs/api.md)
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <memory>
#include <thread>

#include "lfd/cli/commands.h"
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
    // SIGINT and SIGTERM are taken by one thread, which stops the server; every other thread
    // (the server's, the jobs') has them blocked.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    ViewerServer server(*o);
    server.Bind();
    std::thread waiter([&] {
      int signal = 0;
      sigwait(&stop_signals, &signal);
      spdlog::info("serve: signal {}, stopping", signal);
      server.Stop();
    });
    std::printf("lfd serve: http://%s:%d/ (Ctrl-C stops it)\n", o->host.c_str(), server.port());
    std::fflush(stdout);
    server.Serve();
    pthread_kill(waiter.native_handle(), SIGTERM);  // the server stopped on its own: release the waiter
    waiter.join();
    std::printf("lfd serve: stopped\n");
  });
}

}  // namespace lfd::cli
