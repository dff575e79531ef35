#include "lfd/serve/viewer_server.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_geometry.h"
#include "lfd/display/display_json.h"
#include "lfd/emulate/metrics.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/serve/api_error.h"
#include "lfd/serve/request_parameters.h"
#include "lfd/serve/viewer_job.h"
#include "lfd/serve/web_assets.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/log.h"

// Last: httplib.h's system headers define macros (res) that Eigen's headers would trip on.
#include "lfd/serve/http_server.h"

namespace lfd {

void ServeOptions::Check() const {
  LFD_REQUIRE(port >= 0 && port <= 65535, "serve: --port {}; expected 0…65535", port);
  LFD_REQUIRE(!host.empty(), "serve: --host is empty");
  LFD_REQUIRE(view_width >= 0 && view_width <= 4096, "serve: view width {}; expected 0…4096", view_width);
  http.Check();
}

namespace {

// Errors quote what the client sent, which need not be UTF-8: invalid bytes become U+FFFD
// instead of an exception that would take the server down.
void Reply(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
}

void ReplyPng(httplib::Response& res, const cv::Mat& image) {
  std::vector<uint8_t> png;
  cv::imencode(".png", image, png);
  res.set_content(std::string(png.begin(), png.end()), "image/png");
}

// A request's parameters (request_parameters.h): its query string's, then a POST's form
// body's, every name one `allowed` lists, none twice.
class Query {
 public:
  Query(const httplib::Request& req, const std::vector<std::string>& allowed) {
    const size_t mark = req.target.find('?');
    if (mark != std::string::npos) ParseRequestParameters(std::string_view(req.target).substr(mark + 1), allowed, req.path, &values_);
    if (req.method == "POST" && !req.body.empty()) ParseRequestParameters(req.body, allowed, req.path, &values_);
  }
  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  const std::string& Get(const std::string& name) const { return values_.at(name); }
  std::string Or(const std::string& name, const std::string& fallback) const { return Has(name) ? Get(name) : fallback; }

 private:
  std::map<std::string, std::string> values_;
};

// What a request may carry besides its parameters: a POST a form body of them (JSON is not
// taken: one body format, parsed as strictly as the query string), any other request none.
void CheckBody(const httplib::Request& req) {
  const bool declared = req.has_header("Transfer-Encoding") || req.get_header_value<uint64_t>("Content-Length") > 0;
  if (req.method != "POST") {
    // (httplib leaves such a body unread: the connection closes after the answer.)
    if (declared) throw ApiError{400, "", fmt::format("{} {:.80}: takes no body", req.method, req.path)};
    return;
  }
  const std::string type = req.get_header_value("Content-Type");
  if ((!req.body.empty() || !req.files.empty()) && !type.starts_with("application/x-www-form-urlencoded")) {
    throw ApiError{415, "", fmt::format("a body of type \"{:.60}\" is not taken: expected the parameters in the query string or as "
                                        "an application/x-www-form-urlencoded form (JSON bodies are not taken)",
                                        type.empty() ? "(none given)" : type)};
  }
}

double NumberParameter(const Query& q, const std::string& name, double fallback, double lo, double hi) {
  if (!q.Has(name)) return fallback;
  const std::string& text = q.Get(name);
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    throw ApiError{400, name, fmt::format("{}={:.40}: expected a number", name, text)};
  }
  if (v < lo || v > hi) throw ApiError{400, name, fmt::format("{}={}: expected {}…{}", name, v, lo, hi)};
  return v;
}

const std::vector<std::string> kEyeParameters = {"x", "y", "z"};
const std::vector<std::string> kJobParameters = {"display", "scene", "capture", "rig", "method", "retarget", "pixel_samples"};

// The eye of a view request (display mm): x, y, z, each defaulting to the central observer's.
Eigen::Vector3d EyeOf(const Query& q, const Display& display) {
  const Eigen::Vector3d o = display.observer();
  // The library's eye range (display_geometry.h CheckEyePosition), named per parameter here.
  constexpr double kMax = kMaxEyeCoordinateMm;
  return {NumberParameter(q, "x", o.x(), -kMax, kMax), NumberParameter(q, "y", o.y(), -kMax, kMax),
          NumberParameter(q, "z", o.z(), 1.0, kMax)};
}

int IntegerOf(const std::string& text, const std::string& name, int lo, int hi) {
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) {
    throw ApiError{400, name, fmt::format("{} \"{:.40}\": expected an integer {}…{}", name, text, lo, hi)};
  }
  return v;
}

// A capture folder a job may read: a relative path inside the work folder, with no ".." and no
// link out of it, holding a capture.json. Checked after the URL is decoded.
std::filesystem::path CaptureFolderOf(const std::filesystem::path& work, const std::string& name) {
  const std::filesystem::path p(name);
  const auto refuse = [&](const std::string& why) { return ApiError{400, "capture", fmt::format("capture \"{:.80}\": {}", name, why)}; };
  if (name.empty() || p.is_absolute() || name.find('\\') != std::string::npos) throw refuse("expected a folder inside the work folder, relative to it");
  for (const auto& part : p) {
    if (part == ".." || part == ".") throw refuse("expected a path without . or .. in it");
  }
  std::error_code ec;
  const std::filesystem::path root = std::filesystem::canonical(work, ec);
  const std::filesystem::path folder = std::filesystem::weakly_canonical(work / p, ec);
  const auto [r, f] = std::mismatch(root.begin(), root.end(), folder.begin(), folder.end());
  if (ec || r != root.end()) throw refuse("it leads out of the work folder");
  if (!std::filesystem::is_regular_file(folder / "capture.json", ec)) throw refuse("not a capture folder (no capture.json there)");
  // Read now, so that a broken capture.json — or one naming a file outside its folder — is this
  // request's 400, not a failed job.
  try {
    OpenCapture(folder);
  } catch (const InputError& e) {
    throw refuse(e.what());
  }
  return folder;
}

void RequireOneOf(const std::string& value, const std::vector<std::string>& allowed, const char* name, const char* where) {
  if (std::find(allowed.begin(), allowed.end(), value) == allowed.end()) {
    throw ApiError{400, name, fmt::format("{} \"{:.40}\": expected {}", name, value, where)};
  }
}

// POST /api/jobs's parameters, each checked before anything starts.
JobRequest JobRequestOf(const Query& req, const std::filesystem::path& work) {
  JobRequest q;
  q.display = req.Or("display", q.display);
  RequireOneOf(q.display, DisplayPresetNames(), "display", "one of the presets (GET /api/displays)");
  q.capture = req.Or("capture", "");
  q.scene = req.Or("scene", q.capture.empty() ? q.scene : "");
  if (!q.capture.empty() && !q.scene.empty()) throw ApiError{400, "capture", "give a scene or a capture folder, not both"};
  if (q.capture.empty()) {
    RequireOneOf(q.scene, BuiltinSceneNames(), "scene", "a built-in scene (GET /api/scenes)");
  } else {
    q.capture_folder = CaptureFolderOf(work, q.capture);
  }
  q.rig = req.Or("rig", q.rig);
  RequireOneOf(q.rig, RigPresetNames(), "rig", "a rig preset (GET /api/rigs)");
  const std::string method = req.Or("method", q.capture.empty() ? "ray-traced" : "plain");
  const auto m = ParseJobMethod(method);
  if (!m) throw ApiError{400, "method", fmt::format("method \"{:.40}\": expected ray-traced, plain or all-in-focus", method)};
  q.method = *m;
  if (q.method == JobMethod::kRayTraced && !q.capture.empty()) {
    throw ApiError{400, "method", "method ray-traced: a capture folder has no scene to trace; expected plain or all-in-focus"};
  }
  const std::string retarget = req.Or("retarget", "none");
  try {
    q.retarget = ParseRetargetMode(retarget, "retarget");
  } catch (const InputError& e) {
    throw ApiError{400, "retarget", e.what()};
  }
  if (q.retarget != RetargetMode::kNone && q.method == JobMethod::kPlain) {
    throw ApiError{400, "retarget", fmt::format("retarget {}: retargeting needs depth along the rays; expected method ray-traced or all-in-focus", retarget)};
  }
  if (req.Has("pixel_samples")) {
    if (!q.capture.empty()) throw ApiError{400, "pixel_samples", "pixel_samples: a capture folder's job ray-traces nothing"};
    q.pixel_samples = IntegerOf(req.Get("pixel_samples"), "pixel_samples", 1, PixelSampling::kMaxPerAxis);
  }
  return q;
}

}  // namespace

struct ViewerServer::Impl {
  // Stop() may come before Serve() has started httplib's loop, whose stop() is then a no-op
  // (a SIGTERM at start-up would be lost): the request is kept and Serve() honours it.
  std::mutex stop_mutex;
  bool stop_requested = false, serving = false;
  explicit Impl(const ServeOptions& o) : options(o), server(o.http) {}

  ServeOptions options;
  LimitedHttpServer server;
  std::mutex jobs_mutex;
  std::map<int, std::shared_ptr<ViewerJob>> jobs;
  int next_job = 1;
  int bound_port = 0;

  std::shared_ptr<ViewerJob> JobOf(const httplib::Request& req) {
    const int id = IntegerOf(req.matches[1], "job", 1, 1 << 30);
    std::lock_guard<std::mutex> lock(jobs_mutex);
    const auto it = jobs.find(id);
    if (it == jobs.end()) throw ApiError{404, "job", fmt::format("job {} does not exist", id)};
    return it->second;
  }

  // Every handler: the body and the parameters (`allowed`, each once) checked first; an
  // ApiError or an InputError is the client's, anything else ours.
  template <typename F>
  httplib::Server::Handler Guard(std::vector<std::string> allowed, F&& f) {
    return [allowed = std::move(allowed), f](const httplib::Request& req, httplib::Response& res) {
      try {
        CheckBody(req);
        f(req, Query(req, allowed), res);
      } catch (const ApiError& b) {
        nlohmann::json body = {{"error", b.message}};
        if (!b.parameter.empty()) body["parameter"] = b.parameter;
        Reply(res, b.status, body);
      } catch (const InputError& e) {
        Reply(res, 400, {{"error", e.what()}});
      } catch (const std::exception& e) {
        spdlog::error("serve: {} {}: {}", req.method, req.path, e.what());
        Reply(res, 500, {{"error", std::string("internal error: ") + e.what()}});
      }
    };
  }

  // GET /api/jobs/{job}/<what>/{index}.png: a picture per module or camera (the job checks the index).
  void IndexedPng(const std::string& what, const char* index_name, cv::Mat (ViewerJob::*picture)(int) const) {
    server.Get("/api/jobs/([^/]+)/" + what + R"(/([^/]+)\.png)", Guard({}, [this, index_name, picture](const httplib::Request& req, const Query&, httplib::Response& res) {
      const auto job = JobOf(req);
      ReplyPng(res, ((*job).*picture)(IntegerOf(req.matches[2], index_name, 0, 1 << 20)));
    }));
  }

  void Routes() {
    server.Get("/", Guard({}, [](const httplib::Request&, const Query&, httplib::Response& res) { res.set_content(WebAsset("index.html"), "text/html; charset=utf-8"); }));
    server.Get(R"(/(viewer\.js|viewer\.css))", Guard({}, [](const httplib::Request& req, const Query&, httplib::Response& res) {
      const std::string name = req.matches[1];
      res.set_content(WebAsset(name), name.ends_with(".js") ? "text/javascript; charset=utf-8" : "text/css; charset=utf-8");
    }));
    server.Get("/api/displays", Guard({}, [](const httplib::Request&, const Query&, httplib::Response& res) {
      nlohmann::json list = nlohmann::json::array();
      for (const std::string& name : DisplayPresetNames()) {
        const Display d = LoadDisplayPreset(name);
        list.push_back({{"name", name}, {"description", d.description()}, {"modules", d.num_modules()},
                        {"screen_mm", {d.screen_width_mm(), d.screen_height_mm()}}, {"observer_mm", {d.observer().x(), d.observer().y(), d.observer().z()}},
                        {"module_z_mm", d.module(0).centre().z()}});
      }
      Reply(res, 200, list);
    }));
    server.Get("/api/scenes", Guard({}, [](const httplib::Request&, const Query&, httplib::Response& res) { Reply(res, 200, BuiltinSceneNames()); }));
    server.Get("/api/rigs", Guard({}, [](const httplib::Request&, const Query&, httplib::Response& res) {
      nlohmann::json list = nlohmann::json::array();
      for (const std::string& name : RigPresetNames()) list.push_back({{"name", name}, {"cameras", LoadRigPreset(name).cameras.size()}});
      Reply(res, 200, list);
    }));
    // Capture folders in the work folder (a job's own capture, or one put there): job inputs.
    server.Get("/api/captures", Guard({}, [this](const httplib::Request&, const Query&, httplib::Response& res) {
      nlohmann::json list = nlohmann::json::array();
      std::error_code ec;
      for (auto it = std::filesystem::recursive_directory_iterator(options.work, ec); !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
        if (it.depth() >= 3) it.disable_recursion_pending();
        const std::filesystem::path& p = it->path();
        if (p.filename() != "capture.json" || it->is_symlink()) continue;
        const std::string name = std::filesystem::relative(p.parent_path(), options.work).generic_string();
        if (name.find("/.") != std::string::npos || name.starts_with(".")) continue;  // a staging folder
        try {
          list.push_back({{"capture", name}, {"cameras", OpenCapture(p.parent_path()).rig.cameras.size()}});
        } catch (const std::exception& e) {
          spdlog::warn("serve: {} is not a capture lfd can read: {}", name, e.what());
        }
      }
      Reply(res, 200, list);
    }));
    server.Get("/api/jobs", Guard({}, [this](const httplib::Request&, const Query&, httplib::Response& res) {
      nlohmann::json list = nlohmann::json::array();
      std::lock_guard<std::mutex> lock(jobs_mutex);
      for (const auto& [id, job] : jobs) list.push_back(job->Status());
      Reply(res, 200, list);
    }));
    server.Post("/api/jobs", Guard(kJobParameters, [this](const httplib::Request&, const Query& q, httplib::Response& res) {
      const JobRequest request = JobRequestOf(q, options.work);
      std::shared_ptr<ViewerJob> job;
      {
        std::lock_guard<std::mutex> lock(jobs_mutex);
        if (jobs.size() >= 64) throw ApiError{429, "job", "64 jobs already; restart the server for more"};
        const int id = next_job++;
        job = std::make_shared<ViewerJob>(id, request, options.work / fmt::format("job_{:03d}", id), options.view_width);
        jobs[id] = job;
      }
      job->Start();
      Reply(res, 200, job->Status());
    }));
    server.Get(R"(/api/jobs/([^/]+))", Guard({}, [this](const httplib::Request& req, const Query&, httplib::Response& res) { Reply(res, 200, JobOf(req)->Status()); }));
    IndexedPng("modules", "module", &ViewerJob::ModuleImage);
    IndexedPng("depth", "module", &ViewerJob::DepthMap);
    IndexedPng("masks", "camera", &ViewerJob::UsageMask);
    server.Get(R"(/api/jobs/([^/]+)/retarget)", Guard({}, [this](const httplib::Request& req, const Query&, httplib::Response& res) { Reply(res, 200, JobOf(req)->Retargeting()); }));
    server.Get(R"(/api/jobs/([^/]+)/retarget/curves\.png)", Guard({}, [this](const httplib::Request& req, const Query&, httplib::Response& res) { ReplyPng(res, JobOf(req)->RetargetCurves()); }));
    server.Get(R"(/api/jobs/([^/]+)/retarget/histograms\.png)", Guard({}, [this](const httplib::Request& req, const Query&, httplib::Response& res) { ReplyPng(res, JobOf(req)->RetargetHistograms()); }));
    // The emulated view from an eye (display mm); the eye defaults to the central observer.
    server.Get(R"(/api/jobs/([^/]+)/view\.png)", Guard(kEyeParameters, [this](const httplib::Request& req, const Query& q, httplib::Response& res) {
      const auto job = JobOf(req);
      const ViewerJob::View view = job->EmulatedView(EyeOf(q, job->display()));
      res.set_header("X-Lfd-View-Ms", fmt::format("{:.1f}", view.milliseconds));
      ReplyPng(res, view.image);
    }));
    // What the same eye sees of the scene itself (the ray-traced truth), at the view's size.
    server.Get(R"(/api/jobs/([^/]+)/truth\.png)", Guard(kEyeParameters, [this](const httplib::Request& req, const Query& q, httplib::Response& res) {
      const auto job = JobOf(req);
      ReplyPng(res, job->Truth(EyeOf(q, job->display())));
    }));
    // The view against the truth from the same eye: PSNR and SSIM.
    server.Get(R"(/api/jobs/([^/]+)/metrics)", Guard(kEyeParameters, [this](const httplib::Request& req, const Query& q, httplib::Response& res) {
      const auto job = JobOf(req);
      const Eigen::Vector3d eye = EyeOf(q, job->display());
      const ImageMetrics m = CompareImages(job->EmulatedView(eye).image, job->Truth(eye));
      Reply(res, 200, {{"psnr_db", m.psnr_db}, {"ssim", m.ssim}, {"eye_mm", {eye.x(), eye.y(), eye.z()}}});
    }));
    server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty()) return;  // a handler's own error
      if (const auto refusal = LimitedHttpServer::LimitRefusal(req, res.status)) {
        res.set_header("Connection", "close");
        Reply(res, refusal->first, {{"error", refusal->second}});
      } else if (res.status == 404) {
        Reply(res, 404, {{"error", fmt::format("no such path: {:.80}", req.path)}});
      } else if (res.status == 414) {
        Reply(res, 414, {{"error", fmt::format("the request line is over {} bytes, the server's limit", CPPHTTPLIB_REQUEST_URI_MAX_LENGTH)}});
      } else {
        // httplib's own refusals (a malformed request line or header, a bad chunk, a Range).
        Reply(res, res.status, {{"error", fmt::format("HTTP {}: the request is malformed", res.status)}});
      }
    });
  }
};

ViewerServer::ViewerServer(const ServeOptions& options) {
  options.Check();
  impl_ = std::make_unique<Impl>(options);
  if (impl_->options.work.empty()) {
    char pattern[] = "/tmp/lfd-serve-XXXXXX";
    LFD_REQUIRE(mkdtemp(pattern), "serve: cannot make a work folder in /tmp");
    impl_->options.work = pattern;
  }
  // The work folder is lfd's: new, empty, or a viewer's work folder from before (where users
  // also put captures) — never a user's files nor another kind of lfd output, and never replaced.
  ClaimWorkFolder(impl_->options.work, output_kind::kViewerWork);
  impl_->Routes();
}

ViewerServer::~ViewerServer() {
  Stop();
  std::lock_guard<std::mutex> lock(impl_->jobs_mutex);
  for (auto& [id, job] : impl_->jobs) job->Cancel();
  impl_->jobs.clear();  // each waits for its work
}

void ViewerServer::Bind() {
  Impl& m = *impl_;
  if (m.options.port == 0) {
    m.bound_port = m.server.bind_to_any_port(m.options.host.c_str());
    LFD_REQUIRE(m.bound_port > 0, "serve: cannot listen on {} (any port)", m.options.host);
  } else {
    LFD_REQUIRE(m.server.bind_to_port(m.options.host.c_str(), m.options.port), "serve: cannot listen on {}:{} (in use? not this machine's address?)",
                m.options.host, m.options.port);
    m.bound_port = m.options.port;
  }
  m.server.WidenBacklog();
}

void ViewerServer::Serve() {
  {
    std::lock_guard<std::mutex> lock(impl_->stop_mutex);
    if (impl_->stop_requested) return;
    impl_->serving = true;
  }
  impl_->server.listen_after_bind();
}

void ViewerServer::Stop() {
  std::lock_guard<std::mutex> lock(impl_->stop_mutex);
  impl_->stop_requested = true;
  if (!impl_->serving) return;  // Serve() will not start
  // Serve() is starting or running: wait until httplib's loop runs, then stop it. (It starts
  // within microseconds of Serve(); the deadline only guards a listen that never does.)
  impl_->server.WaitUntilListening(std::chrono::seconds(10));
  impl_->server.stop();
}
int ViewerServer::port() const { return impl_->bound_port; }
HttpConnectionCounts ViewerServer::connections() const { return impl_->server.connections(); }

}  // namespace lfd
