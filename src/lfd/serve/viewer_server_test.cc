#include "lfd/serve/viewer_server.h"

#include <atomic>
#include <fstream>
#include <chrono>
#include <random>
#include <thread>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "lfd/capture/rig_json.h"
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
  nlohmann::json RenderedJob(const std::string& scene) { return FinishedJob("display=desk&scene=" + scene); }
  nlohmann::json FinishedJob(const std::string& query) {
    auto c = Client();
    auto r = c.Post(("/api/jobs?" + query).c_str());
    EXPECT_TRUE(r && r->status == 200) << query << ": " << (r ? r->body : "no answer");
    nlohmann::json job = nlohmann::json::parse(r->body);
    for (int i = 0; i < 600 && job["state"] == "running"; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      job = nlohmann::json::parse(c.Get(("/api/jobs/" + std::to_string(job["job"].get<int>())).c_str())->body);
    }
    EXPECT_EQ(job["state"], "done") << job.dump();
    return job;
  }
  // A good request on a fresh connection is answered: whatever came before did not hold the server.
  void ExpectStillServes(const std::string& after) {
    auto c = Client();
    auto r = c.Get("/api/scenes");
    ASSERT_TRUE(r) << "after " << after << ": no answer";
    EXPECT_EQ(r->status, 200) << "after " << after << ": " << r->body;
  }
  std::unique_ptr<ViewerServer> server_;
  std::thread thread_;
};

cv::Mat Png(const std::string& body) { return cv::imdecode(std::vector<uint8_t>(body.begin(), body.end()), cv::IMREAD_COLOR); }

// Waits for a connection count (polled every millisecond) for up to 20 s; whether it came.
template <typename F>
bool Eventually(F condition) {
  return testing::WaitUntil(condition, 20, 1);
}

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// A TCP connection of its own, for what no HTTP client sends (nothing, half a request).
class RawConnection {
 public:
  explicit RawConnection(int port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = fd_ >= 0 && ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
  }
  ~RawConnection() { Close(); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;
  bool connected() const { return connected_; }
  bool Send(const std::string& bytes) { return ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(bytes.size()); }
  // What the server sends until it closes the connection (`closed`) or `seconds` pass.
  std::string Read(double seconds, bool* closed = nullptr) {
    std::string got;
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now()).count();
      pollfd p{fd_, POLLIN, 0};
      if (left <= 0 || ::poll(&p, 1, static_cast<int>(left)) <= 0) break;
      char buffer[4096];
      const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
      if (n <= 0) {
        if (closed) *closed = true;
        return got;
      }
      got.append(buffer, static_cast<size_t>(n));
    }
    if (closed) *closed = false;
    return got;
  }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
  bool connected_ = false;
};

// The JSON body of a raw HTTP answer.
nlohmann::json BodyOf(const std::string& answer) {
  const size_t at = answer.find("\r\n\r\n");
  return at == std::string::npos ? nlohmann::json() : nlohmann::json::parse(answer.substr(at + 4), nullptr, false);
}

// A server of its own (other limits than the fixture's), serving until the end of the scope.
class OwnServer {
 public:
  explicit OwnServer(ServeOptions o) : server_(o) {
    server_.Bind();
    thread_ = std::thread([this] { server_.Serve(); });
  }
  ~OwnServer() {
    server_.Stop();
    thread_.join();
  }
  ViewerServer& operator*() { return server_; }
  ViewerServer* operator->() { return &server_; }
  httplib::Client Client() const {
    httplib::Client c("127.0.0.1", server_.port());
    c.set_read_timeout(60, 0);
    return c;
  }

 private:
  ViewerServer server_;
  std::thread thread_;
};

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
  EXPECT_THAT(c.Get("/api/rigs")->body, HasSubstr("{\"cameras\":18,\"name\":\"linear18\"}"));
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
  // Eight clients hammering the view endpoint, each with its own eyes, for 30 s (at most 400
  // views each); every view is the size asked for.
  std::atomic<int> good{0}, bad{0};
  std::vector<std::thread> clients;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  for (int k = 0; k < 8; ++k) {
    clients.emplace_back([&, k] {
      auto client = Client();
      for (int i = 0; i < 400 && std::chrono::steady_clock::now() < until; ++i) {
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

// 50 connections that connect and send nothing (cpp-httplib's own pool of eight workers let
// them make the next GET wait 7 s): the next GET is answered within 250 ms. Beyond the
// connection budget (64) every newcomer closes the oldest idle connection, so 100 more idle
// ones do not refuse it either; and once they all close the server serves as before.
TEST_F(Viewer, GarbageIdleConnectionsDoNotStarveOtherClients) {
  const auto timed_get = [&](const char* when) {
    auto c = Client();
    const auto start = std::chrono::steady_clock::now();
    auto r = c.Get("/api/scenes");
    const double ms = MillisecondsSince(start);
    ASSERT_TRUE(r) << when;
    EXPECT_EQ(r->status, 200) << when;
    EXPECT_LT(ms, 250.0) << when;
  };
  std::vector<std::unique_ptr<RawConnection>> idle;
  for (int i = 0; i < 50; ++i) {
    idle.push_back(std::make_unique<RawConnection>(server_->port()));
    ASSERT_TRUE(idle.back()->connected());
  }
  // Every one of them taken by the server and waiting for a request.
  ASSERT_TRUE(Eventually([&] { return server_->connections().idle == 50; })) << server_->connections().idle;
  timed_get("50 idle connections");

  const int64_t accepted = server_->connections().accepted;
  for (int i = 0; i < 100; ++i) {
    idle.push_back(std::make_unique<RawConnection>(server_->port()));
    ASSERT_TRUE(idle.back()->connected());
  }
  ASSERT_TRUE(Eventually([&] { return server_->connections().accepted == accepted + 100; }));
  // The oldest idle ones closed for the newcomers, none refused: the budget holds again.
  EXPECT_TRUE(Eventually([&] { return server_->connections().open <= 64; })) << server_->connections().open;
  EXPECT_GE(server_->connections().reclaimed, 150 - 64);
  EXPECT_EQ(server_->connections().refused, 0);
  timed_get("150 idle connections");
  bool closed = false;
  idle.front()->Read(10, &closed);  // the oldest: closed by the server for a newcomer
  EXPECT_TRUE(closed);

  idle.clear();
  ASSERT_TRUE(Eventually([&] { return server_->connections().open == 0; })) << server_->connections().open;
  timed_get("the idle connections closed");
}

// When every connection of the budget is in the middle of a request (half a request each), a
// newcomer is answered 503 at once, with a JSON error naming the limit; as soon as one is free
// the server takes connections again.
TEST_F(Viewer, GarbageBeyondTheConnectionBudgetIsAnswered503AtOnce) {
  ServeOptions o;
  o.port = 0;
  o.work = dir_ / "small";
  o.http.max_connections = 4;
  OwnServer small(o);
  std::vector<std::unique_ptr<RawConnection>> slow;
  for (int i = 0; i < 4; ++i) {
    slow.push_back(std::make_unique<RawConnection>(small->port()));
    ASSERT_TRUE(slow.back()->Send("GET /api/scenes HTTP/1.1\r\nHost: lfd\r\n"));
  }
  ASSERT_TRUE(Eventually([&] { return small->connections().busy == 4; }));
  RawConnection newcomer(small->port());
  const auto start = std::chrono::steady_clock::now();
  bool closed = false;
  const std::string answer = newcomer.Read(10, &closed);
  EXPECT_LT(MillisecondsSince(start), 250.0);
  EXPECT_TRUE(closed);
  EXPECT_THAT(answer, ::testing::StartsWith("HTTP/1.1 503"));
  EXPECT_THAT(BodyOf(answer).value("error", ""), HasSubstr("all 4 connections")) << answer;
  EXPECT_EQ(small->connections().refused, 1);
  // One slow request completes: answered, and its connection closed, there is room again.
  ASSERT_TRUE(slow[0]->Send("Connection: close\r\n\r\n"));
  EXPECT_THAT(slow[0]->Read(10), ::testing::StartsWith("HTTP/1.1 200"));
  ASSERT_TRUE(Eventually([&] { return small->connections().open == 3; }));
  auto c = small.Client();
  auto r = c.Get("/api/rigs");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  slow.clear();
  ASSERT_TRUE(Eventually([&] { return small->connections().open == 0; }));
  EXPECT_EQ(small.Client().Get("/api/scenes")->status, 200);
}

// A request must arrive whole within request_ms however its client trickles it (a header line
// every 20 ms), and a request line that never ends is cut off the same way: 408, JSON, closed.
// Line and headers past 64 KiB, or a chunked body past 8 KiB: 413 naming the limit.
TEST_F(Viewer, GarbageSlowOrEndlessRequestsAreCutOff) {
  ServeOptions o;
  o.port = 0;
  o.work = dir_ / "quick";
  o.http.request_ms = 300;
  OwnServer quick(o);
  {
    RawConnection trickle(quick->port());
    ASSERT_TRUE(trickle.Send("GET /api/scenes HTTP/1.1\r\nHost: lfd\r\n"));
    const auto start = std::chrono::steady_clock::now();
    std::string answer;
    bool closed = false;
    while (!closed && MillisecondsSince(start) < 10000) {
      trickle.Send("X-Trickle: 1\r\n");
      answer += trickle.Read(0.02, &closed);
    }
    EXPECT_TRUE(closed);
    EXPECT_THAT(answer, ::testing::StartsWith("HTTP/1.1 408")) << answer;
    EXPECT_THAT(BodyOf(answer).value("error", ""), HasSubstr("within 0.3 s")) << answer;
  }
  {
    RawConnection endless(quick->port());
    ASSERT_TRUE(endless.Send("GET /" + std::string(1000, 'a')));
    bool closed = false;
    const std::string answer = endless.Read(10, &closed);
    EXPECT_TRUE(closed);
    EXPECT_THAT(answer, ::testing::StartsWith("HTTP/1.1 408")) << answer;
  }
  EXPECT_EQ(quick.Client().Get("/api/scenes")->status, 200);
  {
    RawConnection huge(quick->port());
    std::string headers = "GET /api/scenes HTTP/1.1\r\nHost: lfd\r\n";
    while (headers.size() < 70 * 1024) headers += "X-Filler: " + std::string(100, 'f') + "\r\n";
    huge.Send(headers + "\r\n");
    bool closed = false;
    const std::string answer = huge.Read(10, &closed);
    EXPECT_THAT(answer, ::testing::StartsWith("HTTP/1.1 413")) << answer.substr(0, 300);
    EXPECT_THAT(BodyOf(answer).value("error", ""), HasSubstr("65536 bytes")) << answer.substr(0, 300);
    EXPECT_TRUE(closed);
  }
  {
    RawConnection chunked(quick->port());
    chunked.Send("POST /api/jobs HTTP/1.1\r\nHost: lfd\r\nContent-Type: application/x-www-form-urlencoded\r\n"
                 "Transfer-Encoding: chunked\r\n\r\n4000\r\n" + std::string(0x4000, 'a') + "\r\n0\r\n\r\n");
    const std::string answer = chunked.Read(10);
    EXPECT_THAT(answer, ::testing::StartsWith("HTTP/1.1 413")) << answer.substr(0, 300);
    EXPECT_THAT(BodyOf(answer).value("error", ""), HasSubstr("at most 8192")) << answer.substr(0, 300);
  }
  EXPECT_EQ(quick.Client().Get("/api/scenes")->status, 200);
  EXPECT_EQ(nlohmann::json::parse(quick.Client().Get("/api/jobs")->body).size(), 0u);
}

// Parameters are checked on every endpoint: an unknown one (`scen=towers`) or a repeated one
// (`scene=layers&scene=towers`, even `scene=layers&scene=layers`, or once in the query and
// once in a form body) is a 400 naming it. A body is a form of parameters or nothing: JSON,
// valid or not, is 415 (it was ignored, and the job with the defaults — lfd72 ray traced, the
// heaviest — started); a malformed "form" names what it made of it; 50 MB is 413 saying how
// large a request may be. No bad request starts a job, and after each one the server serves.
TEST_F(Viewer, RefusesBadBodiesAndUnknownOrRepeatedParametersOnEveryEndpoint) {
  auto c = Client();
  const auto expect = [&](const httplib::Result& r, int status, const std::string& parameter, const std::string& text,
                          const std::string& what) {
    ASSERT_TRUE(r) << what;
    EXPECT_EQ(r->status, status) << what << ": " << r->body;
    ASSERT_TRUE(nlohmann::json::accept(r->body)) << what << ": " << r->body;
    const nlohmann::json body = nlohmann::json::parse(r->body);
    EXPECT_EQ(body.value("parameter", ""), parameter) << what << ": " << r->body;
    EXPECT_THAT(body.value("error", ""), HasSubstr(text)) << what << ": " << r->body;
    ExpectStillServes(what);
  };
  const std::string form = "application/x-www-form-urlencoded";
  expect(c.Post("/api/jobs", R"({"display": [1,2)", "application/json"), 415, "", "JSON bodies are not taken", "malformed JSON");
  expect(c.Post("/api/jobs", R"({"display": "desk", "scene": "layers"})", "application/json"), 415, "", "application/json", "valid JSON");
  expect(c.Post("/api/jobs", "display=desk", "text/plain"), 415, "", "text/plain", "a text body");
  expect(c.Post("/api/jobs", R"({"display": [1,2)", form), 400, R"({"display": [1,2)", "unknown parameter", "JSON sent as a form (curl -d)");
  expect(c.Post("/api/jobs?scen=towers"), 400, "scen", "unknown parameter \"scen\": expected display, scene,", "scen=towers");
  expect(c.Post("/api/jobs?display=desk&scene=layers&scene=towers"), 400, "scene", "given twice", "scene twice");
  expect(c.Post("/api/jobs?display=desk&scene=layers&scene=layers"), 400, "scene", "given twice", "the same scene twice");
  expect(c.Post("/api/jobs?display=desk&scene=layers", "scene=towers", form), 400, "scene", "given twice", "scene in the query and the form");
  expect(c.Post("/api/jobs?display=desk&=layers"), 400, "", "without a name", "a nameless parameter");
  expect(c.Post("/api/jobs?display=desk&scene=layers=towers"), 400, "scene", "scene \"layers=towers\"", "a=b=c");
  expect(c.Post("/api/jobs?display=de%zzsk"), 400, "display", "not followed by two hex digits", "a broken %-escape");
  expect(c.Post("/api/jobs?display=desk%"), 400, "display", "not followed by two hex digits", "a cut %-escape");
  httplib::MultipartFormDataItems items = {{"display", "desk", "", ""}};
  expect(c.Post("/api/jobs", items), 415, "", "multipart/form-data", "a multipart form");
  expect(c.Post("/api/jobs", std::string(50 << 20, 'a'), form), 413, "", "the request is too large: its body is 52428800 bytes, at most 8192",
         "a 50 MB form");
  // Asked first (curl's Expect: 100-continue), the 413 comes before the body is sent.
  {
    RawConnection raw(server_->port());
    raw.Send("POST /api/jobs HTTP/1.1\r\nHost: lfd\r\nContent-Type: " + form + "\r\nContent-Length: 52428800\r\nExpect: 100-continue\r\n\r\n");
    bool closed = false;
    const std::string answer = raw.Read(10, &closed);
    EXPECT_THAT(answer, ::testing::StartsWith("HTTP/1.1 413")) << answer;
    EXPECT_THAT(BodyOf(answer).value("error", ""), HasSubstr("at most 8192")) << answer;
    EXPECT_TRUE(closed);
    ExpectStillServes("Expect: 100-continue with 50 MB");
  }
  for (const std::string path : {"/", "/viewer.js", "/api/displays", "/api/scenes", "/api/rigs", "/api/captures", "/api/jobs", "/api/jobs/1",
                                 "/api/jobs/1/modules/0.png", "/api/jobs/1/depth/0.png", "/api/jobs/1/masks/0.png", "/api/jobs/1/retarget",
                                 "/api/jobs/1/retarget/curves.png", "/api/jobs/1/retarget/histograms.png", "/api/jobs/1/view.png",
                                 "/api/jobs/1/truth.png", "/api/jobs/1/metrics"}) {
    expect(c.Get((path + "?bogus=1").c_str()), 400, "bogus", "unknown parameter \"bogus\"", path + "?bogus=1");
  }
  for (const std::string path : {"/api/jobs/1/view.png", "/api/jobs/1/truth.png", "/api/jobs/1/metrics"}) {
    expect(c.Get((path + "?x=1&x=2").c_str()), 400, "x", "given twice", path + "?x=1&x=2");
    expect(c.Get((path + "?x=1&w=2").c_str()), 400, "w", "expected x, y, z", path + "?w=2");
  }
  // A GET with a body: refused, and the body is not taken for the next request.
  {
    RawConnection raw(server_->port());
    const std::string smuggled = "GET /api/rigs HTTP/1.1\r\nHost: lfd\r\n\r\n";
    raw.Send("GET /api/scenes HTTP/1.1\r\nHost: lfd\r\nContent-Length: " + std::to_string(smuggled.size()) + "\r\n\r\n" + smuggled);
    bool closed = false;
    const std::string answer = raw.Read(10, &closed);
    EXPECT_THAT(answer, ::testing::StartsWith("HTTP/1.1 400")) << answer;
    EXPECT_THAT(answer, HasSubstr("takes no body")) << answer;
    EXPECT_THAT(answer, ::testing::Not(HasSubstr("linear18"))) << answer;  // the rigs were not served
    EXPECT_TRUE(closed);
  }
  // A POST without Content-Length has no body (it waited for the read timeout): answered at once.
  {
    RawConnection raw(server_->port());
    raw.Send("POST /api/jobs?display=nope HTTP/1.1\r\nHost: lfd\r\nConnection: close\r\n\r\n");
    const auto start = std::chrono::steady_clock::now();
    const std::string answer = raw.Read(10);
    EXPECT_LT(MillisecondsSince(start), 2500.0);  // not the 5 s read timeout
    EXPECT_THAT(answer, ::testing::StartsWith("HTTP/1.1 400")) << answer;
    EXPECT_EQ(BodyOf(answer).value("parameter", ""), "display") << answer;
  }
  EXPECT_EQ(nlohmann::json::parse(c.Get("/api/jobs")->body).size(), 0u);  // nothing started
  // A good job still starts, by query or by form.
  auto job = c.Post("/api/jobs", "display=desk&scene=layers&pixel_samples=1", form);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->status, 200) << job->body;
  EXPECT_EQ(nlohmann::json::parse(job->body)["display"], "desk");
}

// A capture.json placed in the work folder names files outside its folder ("rig":
// "/etc/passwd", "colour": "../../../cap/…"): the job is refused with 400 naming the field,
// before anything starts, and the server goes on.
TEST_F(Viewer, RefusesBadCapturesWhosePathsLeaveTheirFolder) {
  const std::filesystem::path evil = dir_ / "work" / "evil";
  std::filesystem::create_directories(evil);
  WriteRigFile(LoadRigPreset("linear18"), evil / "rig.json");
  auto c = Client();
  for (const auto& [fields, field] : std::vector<std::pair<std::string, std::string>>{
           {R"("rig": "/etc/passwd")", "rig"},
           {R"("rig": "../../../../../../../../etc/passwd")", "rig"},
           {R"("rig": "rig.json", "colour": "../../../cap/frames/{frame:06d}/{camera}.png")", "colour"},
           {R"("rig": "rig.json", "colour": "/etc/{camera}{frame}")", "colour"}}) {
    std::ofstream(evil / "capture.json") << R"({"format": "lfd-capture", "version": 1, "frames": 1, )" + fields + "}";
    auto r = c.Post("/api/jobs?display=desk&capture=evil");
    ASSERT_TRUE(r) << fields;
    EXPECT_EQ(r->status, 400) << fields << ": " << r->body;
    const nlohmann::json body = nlohmann::json::parse(r->body);
    EXPECT_EQ(body.value("parameter", ""), "capture") << r->body;
    EXPECT_THAT(body.value("error", ""), HasSubstr("capture.json: " + field + ": ")) << r->body;
    EXPECT_THAT(body.value("error", ""), HasSubstr("lies outside the capture folder")) << r->body;
    EXPECT_THAT(body.value("error", ""), ::testing::Not(HasSubstr("root:"))) << r->body;
    ExpectStillServes(fields);
  }
  EXPECT_EQ(nlohmann::json::parse(c.Get("/api/jobs")->body).size(), 0u);
  EXPECT_EQ(nlohmann::json::parse(c.Get("/api/captures")->body).size(), 0u);  // not listed either
}

std::string ParameterOf(const httplib::Result& r) {
  return r && !r->body.empty() ? nlohmann::json::parse(r->body).value("parameter", "") : "";
}

// Method, retargeting, rig and capture folder are checked before a job starts; a capture folder
// must lie inside the work folder, however it is spelled or linked.
TEST_F(Viewer, RefusesBadJobParametersAndCapturesOutsideTheWorkFolder) {
  const std::filesystem::path outside = dir_ / "outside";
  std::filesystem::create_directories(outside);
  std::ofstream(outside / "capture.json") << "{}";
  std::filesystem::create_directory_symlink(outside, dir_ / "work" / "link");
  std::filesystem::create_directories(dir_ / "work" / "empty");
  auto c = Client();
  for (const auto& [query, parameter] : std::vector<std::pair<std::string, std::string>>{
           {"method=foo", "method"}, {"retarget=zig", "retarget"}, {"rig=nope", "rig"}, {"rig=../rig.json", "rig"},
           {"method=plain&retarget=linear", "retarget"}, {"capture=../outside", "capture"},
           {"capture=%2e%2e%2foutside", "capture"}, {"capture=" + outside.string(), "capture"}, {"capture=link", "capture"},
           {"capture=empty", "capture"}, {"capture=.", "capture"}, {"capture=empty%2f..%2f..%2foutside", "capture"},
           {"capture=link&scene=layers", "capture"}, {"capture=%252e%252e%252foutside", "capture"},
           {"pixel_samples=0", "pixel_samples"}, {"pixel_samples=9", "pixel_samples"}, {"pixel_samples=2x", "pixel_samples"},
           {"pixel_samples=", "pixel_samples"}, {"pixel_samples=-1", "pixel_samples"}}) {
    auto r = c.Post(("/api/jobs?display=desk&" + query).c_str());
    ASSERT_TRUE(r) << query;
    EXPECT_EQ(r->status, 400) << query << ": " << r->body;
    EXPECT_EQ(ParameterOf(r), parameter) << query << ": " << r->body;
  }
  EXPECT_EQ(nlohmann::json::parse(c.Get("/api/jobs")->body).size(), 0u);
  EXPECT_EQ(nlohmann::json::parse(c.Get("/api/captures")->body).size(), 0u);  // not through the link
}

// Plain conversion of the scene captured with linear18: module images and usage masks, no
// depth and no retargeting; then its capture, listed, converted again as a capture folder
// gives the same images and has no truth.
TEST_F(Viewer, PlainConversionServesUsageMasksAndItsCaptureIsAJobInput) {
  const nlohmann::json job = FinishedJob("display=desk&scene=layers&method=plain");
  EXPECT_EQ(job["cameras"], 18);
  EXPECT_EQ(job["pixel_samples"], 9);  // the ground truth's 3×3 by default
  const std::string base = "/api/jobs/" + std::to_string(job["job"].get<int>());
  auto c = Client();
  auto mask = c.Get((base + "/masks/9.png").c_str());
  ASSERT_EQ(mask->status, 200);
  const cv::Mat m = cv::imdecode(std::vector<uint8_t>(mask->body.begin(), mask->body.end()), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m.type(), CV_8U);
  EXPECT_GT(cv::countNonZero(m), 0);                       // the central camera is read …
  EXPECT_LT(cv::countNonZero(m), m.rows * m.cols);         // … not all of it
  EXPECT_EQ(ParameterOf(c.Get((base + "/masks/18.png").c_str())), "camera");
  EXPECT_EQ(c.Get((base + "/depth/0.png").c_str())->status, 409);
  EXPECT_EQ(c.Get((base + "/retarget").c_str())->status, 409);
  EXPECT_GT(nlohmann::json::parse(c.Get((base + "/metrics").c_str())->body)["psnr_db"].get<double>(), 14.0);

  const nlohmann::json captures = nlohmann::json::parse(c.Get("/api/captures")->body);
  ASSERT_EQ(captures.size(), 1u) << captures.dump();
  EXPECT_EQ(captures[0]["capture"], "job_001/capture");
  const nlohmann::json again = FinishedJob("display=desk&capture=job_001/capture");
  EXPECT_EQ(again["method"], "plain");
  EXPECT_EQ(again["has_truth"], false);
  const std::string other = "/api/jobs/" + std::to_string(again["job"].get<int>());
  EXPECT_EQ(c.Get((other + "/modules/5.png").c_str())->body, c.Get((base + "/modules/5.png").c_str())->body);
  EXPECT_EQ(c.Get((other + "/truth.png").c_str())->status, 409);
  EXPECT_EQ(c.Get((other + "/view.png").c_str())->status, 200);
  EXPECT_EQ(c.Post("/api/jobs?display=desk&capture=job_001/capture&method=ray-traced")->status, 400);
  EXPECT_EQ(c.Post("/api/jobs?display=desk&capture=job_001/capture&pixel_samples=2")->status, 400);
}

// Linear retargeting of the ray-traced light field: its function as JSON and its plots; the
// view against the truth traced through the same function.
TEST_F(Viewer, ARetargetedJobServesItsFunctionAndPlots) {
  // One ray a pixel: tracing through the function is the slow part, and sampling is not tested here.
  const nlohmann::json job = FinishedJob("display=desk&scene=layers&retarget=linear&pixel_samples=1");
  EXPECT_EQ(job["pixel_samples"], 1);
  const std::string base = "/api/jobs/" + std::to_string(job["job"].get<int>());
  auto c = Client();
  const nlohmann::json f = nlohmann::json::parse(c.Get((base + "/retarget").c_str())->body);
  EXPECT_EQ(f["mode"], "linear");
  ASSERT_TRUE(f.contains("retarget") && f.contains("histogram")) << f.dump();
  // The placed range goes onto the display's budget.
  EXPECT_NEAR(f["clusters"][0]["display_from"].get<double>(), f["display_depth_range"][0].get<double>(), 1e-6);
  for (const char* plot : {"/retarget/curves.png", "/retarget/histograms.png"}) {
    auto r = c.Get((base + plot).c_str());
    ASSERT_EQ(r->status, 200) << plot;
    EXPECT_GT(Png(r->body).cols, 300) << plot;
  }
  EXPECT_GT(nlohmann::json::parse(c.Get((base + "/metrics").c_str())->body)["psnr_db"].get<double>(), 20.0);
}

// Garbage: random paths and parameters (URL-encoded random bytes, broken %-escapes; unknown,
// nameless and repeated names) on every endpoint, by GET and POST, POSTs with random bodies
// as forms, JSON, text and multipart, and raw bytes that are not HTTP at all. Every request
// is answered with a client error (never 500, never a crash), no job but the one real request
// starts, nothing outside the work folder appears, and the server serves throughout.
TEST_F(Viewer, GarbageRequestsGetClientErrorsAndTheServerKeepsServing) {
  std::mt19937 rng(20261215);
  const auto random_text = [&](int max_length) {
    std::string t;
    const int n = std::uniform_int_distribution<int>(0, max_length)(rng);
    for (int i = 0; i < n; ++i) t += static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
    return t;
  };
  const std::vector<std::string> paths = {"/api/jobs", "/api/jobs/1", "/api/jobs/1/view.png", "/api/jobs/1/masks/0.png",
                                          "/api/jobs/1/retarget", "/api/jobs/1/retarget/curves.png", "/api/captures",
                                          "/api/jobs/1/modules/0.png", "/api/jobs/1/metrics", "/api/rigs"};
  // Known names, unknown ones, a nameless one; four names at random repeat one now and then.
  const std::vector<std::string> names = {"display", "scene", "capture", "method", "retarget", "rig", "x", "y", "z", "pixel_samples", "scen", ""};
  // POST bodies: none, or random bytes as a form, as JSON, as text, as a broken multipart form.
  const std::vector<std::string> types = {"application/x-www-form-urlencoded", "application/json", "text/plain", "multipart/form-data; boundary=zz"};
  auto c = Client();
  int client_errors = 0, jobs_started = 0;
  for (int i = 0; i < 300; ++i) {
    std::string path = paths[rng() % paths.size()];
    if (rng() % 3 == 0) path += "/" + httplib::detail::encode_query_param(random_text(12));
    std::string query;
    for (int k = 0, n = static_cast<int>(rng() % 4); k < n; ++k) {
      // Mostly well encoded; now and then raw bytes with broken %-escapes.
      const std::string value = rng() % 5 ? httplib::detail::encode_query_param(random_text(16)) : "%" + std::to_string(rng() % 100) + "%z";
      query += (k ? "&" : "?") + names[rng() % names.size()] + "=" + value;
    }
    // A valid-looking job now and then, so that the job endpoints see garbage beside a real job.
    if (i == 0) query = "?display=desk&scene=layers";
    const int kind = i == 0 ? 3 : static_cast<int>(rng() % 6);  // 0–2 GET, 3–4 POST, 5 POST with a body
    auto r = kind < 3    ? c.Get((path + query).c_str())
             : kind < 5 ? c.Post((path + query).c_str())
                        : c.Post((path + query).c_str(), random_text(200), types[rng() % types.size()].c_str());
    ASSERT_TRUE(r) << path << query;
    EXPECT_LT(r->status, 500) << path << query << ": " << r->body;
    if (r->status >= 400) {
      EXPECT_TRUE(nlohmann::json::accept(r->body)) << path << query << ": " << r->body;
      ++client_errors;
    }
    if (kind >= 3 && path == "/api/jobs" && r->status == 200) ++jobs_started;
    if (i % 25 == 24) ExpectStillServes("garbage request " + std::to_string(i));
  }
  // Only requests answered 200 started jobs (the first, and a bare POST's default job).
  EXPECT_GE(jobs_started, 1);
  EXPECT_EQ(nlohmann::json::parse(c.Get("/api/jobs")->body).size(), static_cast<size_t>(jobs_started));
  EXPECT_GT(client_errors, 200) << client_errors << " of 300";  // garbage is refused, not taken for a job or a picture
  // Raw bytes that are not HTTP, on fresh connections.
  for (int i = 0; i < 20; ++i) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(fd, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<uint16_t>(server_->port()));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
    const std::string bytes = random_text(2000) + (i % 2 ? "\r\n\r\n" : "");
    EXPECT_GE(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL), 0);
    ::close(fd);
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename(), "work") << "written outside the work folder: " << entry.path();
  }
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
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

// The connection limits are checked like every option, naming the one out of range.
TEST_F(ViewerOptions, RefusesConnectionLimitsOutOfRange) {
  const auto refusal = [](auto change) {
    ServeOptions o;
    change(o.http);
    return testing::InputErrorMessage([&] { o.Check(); });
  };
  EXPECT_THAT(refusal([](HttpLimits& h) { h.max_connections = 0; }), HasSubstr("max_connections 0"));
  EXPECT_THAT(refusal([](HttpLimits& h) { h.max_connections = 100000; }), HasSubstr("max_connections 100000"));
  EXPECT_THAT(refusal([](HttpLimits& h) { h.request_ms = 0; }), HasSubstr("request_ms 0"));
  EXPECT_THAT(refusal([](HttpLimits& h) { h.idle_ms = -5; }), HasSubstr("idle_ms -5"));
  EXPECT_THAT(refusal([](HttpLimits& h) { h.max_header_bytes = 10; }), HasSubstr("max_header_bytes 10"));
  EXPECT_THAT(refusal([](HttpLimits& h) { h.max_drained_bytes = 1; }), HasSubstr("max_drained_bytes 1"));
  EXPECT_NO_THROW(ServeOptions().Check());
}

}  // namespace
}  // namespace lfd
