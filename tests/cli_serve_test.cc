// `lfd serve` over the real binary (docs/api.md): SIGINT and SIGTERM stop it cleanly, while a
// job is running: exit code 0 within seconds, the job's finished module images kept, no
// staging folder left behind.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <regex>

#include "tests/cli_fixture.h"
#include "tests/cli_process.h"

// Last: its system headers define macros (res) that Eigen's headers would trip on.
#include <httplib.h>

namespace {

using lfd::testing::Cli;
using lfd::testing::Process;

class Serve : public Cli {};

TEST_F(Serve, StopsCleanlyOnSigintAndSigtermWhileAJobRuns) {
  for (const int signal : {SIGINT, SIGTERM}) {
    const std::filesystem::path work = dir_ / ("work_" + std::to_string(signal));
    Process server("serve --port 0 --work " + work.string(), dir_ / ("serve_" + std::to_string(signal) + ".txt"));
    int port = 0;
    for (int i = 0; i < 200 && port == 0; ++i) {
      std::smatch m;
      const std::string out = server.Out();
      if (std::regex_search(out, m, std::regex(R"(http://127\.0\.0\.1:(\d+)/)"))) port = std::stoi(m[1]);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_GT(port, 0) << "lfd serve did not say where it listens";
    httplib::Client client("127.0.0.1", port);
    // lfd72 ray traced: seconds of work, so the signal comes while it runs.
    auto job = client.Post("/api/jobs?display=lfd72&scene=default");
    ASSERT_TRUE(job && job->status == 200);
    for (int i = 0; i < 200 && !std::filesystem::exists(work / "job_001" / "module_001.png"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    server.Signal(signal);
    EXPECT_EQ(server.WaitFor(20), 0) << "signal " << signal;
    EXPECT_TRUE(std::filesystem::exists(work / "job_001" / "module_000.png")) << "signal " << signal;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(work)) {
      EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
    }
    EXPECT_FALSE(client.Get("/api/jobs")) << "signal " << signal << ": still answering";
  }
}

}  // namespace
