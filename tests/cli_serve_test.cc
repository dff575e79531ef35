// `lfd serve` over the real binary (docs/api.md): SIGINT and SIGTERM stop it cleanly, while a
// job is running: exit code 0 within seconds, the job's finished module images kept, no
// staging folder left behind; 50 idle connections do not delay the next request.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <memory>
#include <regex>

#include "tests/cli_fixture.h"
#include "tests/cli_process.h"

// Last: its system headers define macros (res) that Eigen's headers would trip on.
#include <httplib.h>

namespace {

using lfd::testing::Cli;
using lfd::testing::Process;
using lfd::testing::WaitUntil;

class Serve : public Cli {};

// The port `lfd serve --port 0` says it listens on (0 when it does not say so within 60 s).
int PortOf(Process& server) {
  int port = 0;
  WaitUntil([&] {
    std::smatch m;
    const std::string out = server.Out();
    if (std::regex_search(out, m, std::regex(R"(http://127\.0\.0\.1:(\d+)/)"))) port = std::stoi(m[1]);
    return port > 0;
  });
  return port;
}

TEST_F(Serve, StopsCleanlyOnSigintAndSigtermWhileAJobRuns) {
  for (const int signal : {SIGINT, SIGTERM}) {
    const std::filesystem::path work = dir_ / ("work_" + std::to_string(signal));
    Process server("serve --port 0 --work " + work.string(), dir_ / ("serve_" + std::to_string(signal) + ".txt"));
    const int port = PortOf(server);
    ASSERT_GT(port, 0) << "lfd serve did not say where it listens";
    httplib::Client client("127.0.0.1", port);
    // lfd72 ray traced: seconds of work, so the signal comes while it runs.
    auto job = client.Post("/api/jobs?display=lfd72&scene=default");
    ASSERT_TRUE(job && job->status == 200);
    WaitUntil([&] { return std::filesystem::exists(work / "job_001" / "module_001.png"); });
    server.Signal(signal);
    EXPECT_EQ(server.WaitFor(20), 0) << "signal " << signal;
    EXPECT_TRUE(std::filesystem::exists(work / "job_001" / "module_000.png")) << "signal " << signal;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(work)) {
      EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
    }
    EXPECT_FALSE(client.Get("/api/jobs")) << "signal " << signal << ": still answering";
  }
}

// Issue 26 item 7 as it was found: with 50 TCP connections open to `lfd serve`, connected and
// sending nothing, the next GET waited 7 s (cpp-httplib's workers each held by an idle
// connection). Now it is answered within 250 ms, and again after they close.
TEST_F(Serve, FiftyIdleConnectionsDoNotDelayTheNextRequest) {
  Process server("serve --port 0 --work " + (dir_ / "work").string(), dir_ / "serve.txt");
  const int port = PortOf(server);
  ASSERT_GT(port, 0) << "lfd serve did not say where it listens";
  std::vector<int> idle;
  for (int i = 0; i < 50; ++i) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
    idle.push_back(fd);
  }
  for (const char* when : {"with 50 idle connections open", "after they closed"}) {
    httplib::Client client("127.0.0.1", port);
    const auto start = std::chrono::steady_clock::now();
    auto r = client.Get("/api/scenes");
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(r) << when;
    EXPECT_EQ(r->status, 200) << when;
    EXPECT_LT(ms, 250.0) << when;
    for (const int fd : idle) ::close(fd);
    idle.clear();
  }
  server.Signal(SIGTERM);
  EXPECT_EQ(server.WaitFor(20), 0);
}

}  // namespace
