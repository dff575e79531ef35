#include "lfd/serve/viewer_server.h"

#include <atomic>
#include <fstream>
#include <chrono>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "lfd/util/testing.h"

// Last: its system headers define macros (res) that Eigen's headers would trip on.
#include <httplib.h>

namespace lfd {
namespace {

using ::testing::HasSubstr;

class Viewer : public testing::TempDirTest {
 protected:
  void SetUp() override {
    testing::TempDirTest::SetUp();
    ServeOptions o;
    o.port = 0;
    o.work = dir_ / "work";
    o.view_width = 320;
    server_ = std::make_unique<ViewerServer>(o);
    server_->Bind();
    thread_ = std::thread([this] { server_->Serve(); });
  }
  void TearDown() override {
    server_->Stop();
    thread_.join();
    server_.reset();
    testing::TempDirTest::TearDown();
  }
  httplib::Client Client() const {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(60, 0);
    return c;
  }
  // A finished job of `scene` on the desk display (small and quick).
  nlohmann::json RenderedJob(const std::string& scene) {
    auto c = Client();
    auto r = c.Post(("/api/jobs?display=desk&scene=" + scene).c_str());
    EXPECT_TRUE(r && r->status == 200);
    nlohmann::json job = nlohmann::json::parse(r->body);
    for (int i = 0; i < 600 && job["state"] == "running"; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      job = nlohmann::json::parse(c.Get(("/api/jobs/" + std::to_string(job["job"].get<int>())).c_str())->body);
    }
    EXPECT_EQ(job["state"], "done") << job.dump();
    return job;
  }
  std::unique_ptr<ViewerServer> server_;
  std::thread thread_;
};

cv::Mat Png(const std::string& body) { return cv::imdecode(std::vector<uint8_t>(body.begin(), body.end()), cv::IMREAD_COLOR); }

TEST_F(Viewer, ServesThePageAndRefusesWhatIsNotThere) {
  auto c = Client();
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_THAT(page->body, HasSubstr("lfd viewer"));
  EXPECT_EQ(c.Get("/viewer.js")->status, 200);
  for (const char* path : {"/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/..%2f..%2fetc%2fpasswd", "/api/jobs/..%2f..%2fetc%2fpasswd",
                           "/viewer.js/../../../etc/passwd", "/%252e%252e/etc/passwd", "/nothing.html"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_NE(r->status, 200) << path;
    EXPECT_THAT(r->body, ::testing::Not(HasSubstr("root:"))) << path;
  }
  auto missing = c.Get("/no/such/thing");
  EXPECT_EQ(missing->status, 404);
  EXPECT_THAT(nlohmann::json::parse(missing->body)["error"].get<std::string>(), HasSubstr("no such path"));
  auto displays = nlohmann::json::parse(c.Get("/api/displays")->body);
  EXPECT_GE(displays.size(), 10u);
  EXPECT_THAT(c.Get("/api/scenes")->body, HasSubstr("layers"));
  // Bad parameters: 400 naming the parameter, and nothing is started.
  for (const auto& [query, parameter] : std::vector<std::pair<std::string, std::string>>{
           {"display=nope", "display"}, {"display=../../etc/passwd", "display"}, {"scene=%2e%2e%2fscene.json", "scene"}}) {
    auto r = c.Post(("/api/jobs?" + query).c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << query;
    EXPECT_EQ(nlohmann::json::parse(r->body)["parameter"], parameter) << query;
  }
  EXPECT_EQ(nlohmann::json::parse(c.Get("/api/jobs")->body).size(), 0u);
  EXPECT_EQ(c.Get("/api/jobs/7")->status, 404);
  EXPECT_EQ(c.Get("/api/jobs/x7")->status, 400);
}

// A job renders the module images; the view follows the eye with the parallax of the scene's
// depth, and eight clients at once get correct views.
TEST_F(Viewer, AJobsViewFollowsTheEyeForManyClientsAtOnce) {
  const nlohmann::json job = RenderedJob("layers");
  const std::string base = "/api/jobs/" + std::to_string(job["job"].get<int>());
  auto c = Client();
  auto module = c.Get((base + "/modules/0.png").c_str());
  ASSERT_EQ(module->status, 200);
  EXPECT_FALSE(Png(module->body).empty());
  EXPECT_EQ(c.Get((base + "/depth/3.png").c_str())->status, 200);
  EXPECT_EQ(c.Get((base + "/modules/9999.png").c_str())->status, 400);
  auto left = c.Get((base + "/view.png?x=-150&z=600").c_str()), right = c.Get((base + "/view.png?x=150&z=600").c_str());
  ASSERT_EQ(left->status, 200);
  ASSERT_EQ(right->status, 200);
  EXPECT_TRUE(left->has_header("X-Lfd-View-Ms"));
  const cv::Mat a = Png(left->body), b = Png(right->body);
  ASSERT_EQ(a.cols, 320);
  EXPECT_LT(cv::PSNR(a, b), 40.0);  // the layers in front of and behind the screen move between the eyes
  auto metrics = nlohmann::json::parse(c.Get((base + "/metrics?x=0&z=600").c_str())->body);
  EXPECT_GT(metrics["psnr_db"].get<double>(), 15.0);
  for (const auto& [query, parameter] : std::vector<std::pair<std::string, std::string>>{
           {"x=abc", "x"}, {"z=-5", "z"}, {"y=1e400", "y"}, {"x=nan", "x"}}) {
    auto r = c.Get((base + "/view.png?" + query).c_str());
    EXPECT_EQ(r->status, 400) << query;
    EXPECT_EQ(nlohmann::json::parse(r->body)["parameter"], parameter) << query;
  }
  // Eight clients, each asking for views of its own eyes for at most 5 s.
  std::atomic<int> good{0}, bad{0};
  std::vector<std::thread> clients;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (int k = 0; k < 8; ++k) {
    clients.emplace_back([&, k] {
      auto client = Client();
      for (int i = 0; i < 20 && std::chrono::steady_clock::now() < until; ++i) {
        auto r = client.Get((base + "/view.png?x=" + std::to_string(-200 + 50 * k) + "&z=600").c_str());
        const bool ok = r && r->status == 200 && Png(r->body).cols == 320;
        (ok ? good : bad) += 1;
      }
    });
  }
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(bad, 0);
  EXPECT_GE(good, 8);
}

class ViewerOptions : public testing::TempDirTest {};

TEST_F(ViewerOptions, RefusesAFolderOfSomeoneElsesFiles) {
  const std::filesystem::path& dir = dir_;  // the fixture's own folder, removed by it
  std::ofstream(dir / "mine.txt") << "not lfd's";
  ServeOptions o;
  o.work = dir;
  EXPECT_THAT(testing::InputErrorMessage([&] { ViewerServer s(o); }), HasSubstr(dir.string()));
  EXPECT_TRUE(std::filesystem::exists(dir / "mine.txt"));
  o.port = 70000;
  EXPECT_THAT(testing::InputErrorMessage([&] { o.Check(); }), HasSubstr("--port 70000"));
}

}  // namespace
}  // namespace lfd
