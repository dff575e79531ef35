#include "lfd/serve/viewer_server.h"

#include <atomic>
#include <charconv>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "lfd/display/display_json.h"
#include "lfd/emulate/emulator.h"
#include "lfd/emulate/metrics.h"
#include "lfd/emulate/module_images.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/renderers.h"
#include "lfd/scene/scene_json.h"
#include "lfd/serve/web_assets.h"
#include "lfd/util/depth_picture.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/image_io.h"
#include "lfd/util/log.h"
#include "lfd/util/timer.h"

// Last: its system headers define macros (res) that Eigen's headers would trip on.
#include <httplib.h>

namespace lfd {

void ServeOptions::Check() const {
  LFD_REQUIRE(port >= 0 && port <= 65535, "serve: --port {}; expected 0…65535", port);
  LFD_REQUIRE(!host.empty(), "serve: --host is empty");
  LFD_REQUIRE(view_width >= 0 && view_width <= 4096, "serve: view width {}; expected 0…4096", view_width);
}

namespace {

// A request the API cannot take: HTTP `status` with {"error", "parameter"}.
struct BadRequest {
  int status;
  std::string parameter, message;
};

void Reply(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void ReplyPng(httplib::Response& res, const cv::Mat& image) {
  std::vector<uint8_t> png;
  cv::imencode(".png", image, png);
  res.set_content(std::string(png.begin(), png.end()), "image/png");
}

double NumberParameter(const httplib::Request& req, const std::string& name, double fallback, double lo, double hi) {
  if (!req.has_param(name)) return fallback;
  const std::string text = req.get_param_value(name);
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    throw BadRequest{400, name, fmt::format("{}={:.40}: expected a number", name, text)};
  }
  if (v < lo || v > hi) throw BadRequest{400, name, fmt::format("{}={}: expected {}…{}", name, v, lo, hi)};
  return v;
}

// The eye of a view request (display mm): x, y, z, each defaulting to the central observer's.
Eigen::Vector3d EyeOf(const httplib::Request& req, const Display& display) {
  const Eigen::Vector3d o = display.observer();
  return {NumberParameter(req, "x", o.x(), -1e5, 1e5), NumberParameter(req, "y", o.y(), -1e5, 1e5), NumberParameter(req, "z", o.z(), 1.0, 1e5)};
}

int IntegerOf(const std::string& text, const std::string& name, int lo, int hi) {
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) {
    throw BadRequest{400, name, fmt::format("{} \"{:.40}\": expected an integer {}…{}", name, text, lo, hi)};
  }
  return v;
}

struct Job {
  int id = 0;
  std::string display_name, scene_name;
  Display display;
  Scene scene;
  std::filesystem::path folder;
  std::atomic<int> done{0};
  std::atomic<bool> cancel{false};
  std::atomic<int> state{0};  // 0 running, 1 done, 2 failed
  std::string error;
  std::vector<cv::Mat> depth;
  ModuleImages images;
  std::unique_ptr<Emulator> emulator;
  std::unique_ptr<RayTracer> tracer;
  std::mutex mutex;  // images, depth, error while running
  std::thread worker;

  Job(int i, std::string d, std::string s, Display dd, Scene sc, std::filesystem::path f)
      : id(i), display_name(std::move(d)), scene_name(std::move(s)), display(std::move(dd)), scene(std::move(sc)), folder(std::move(f)) {}

  nlohmann::json Status() const {
    static const char* states[] = {"running", "done", "failed"};
    nlohmann::json j = {{"job", id}, {"display", display_name}, {"scene", scene_name}, {"state", states[state.load()]},
                        {"modules_done", done.load()}, {"modules", display.num_modules()}};
    if (state == 2) j["error"] = error;
    return j;
  }

  void Run(int view_width) {
    try {
      tracer = std::make_unique<RayTracer>(scene, DisplayFromWorld(scene, display), 0);
      std::filesystem::create_directories(folder);
      images.images.resize(static_cast<size_t>(display.num_modules()));
      depth.resize(static_cast<size_t>(display.num_modules()));
      for (int m = 0; m < display.num_modules() && !cancel; ++m) {
        RenderedImage r = RenderModule(*tracer, display, m);
        WritePng(folder / fmt::format("module_{:03d}.png", m), r.colour);
        {
          std::lock_guard<std::mutex> lock(mutex);
          images.images[static_cast<size_t>(m)] = std::move(r.colour);
          depth[static_cast<size_t>(m)] = std::move(r.depth);
        }
        ++done;
      }
      if (cancel) throw InputError("cancelled: the server is stopping");
      EmulatorOptions o;
      if (view_width > 0) {
        o.width = view_width;
        o.height = static_cast<int>(std::lround(view_width * display.screen_height_mm() / display.screen_width_mm()));
      }
      emulator = std::make_unique<Emulator>(display, o);
      state = 1;
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex);
      error = e.what();
      state = 2;
    }
  }
};

}  // namespace

struct ViewerServer::Impl {
  ServeOptions options;
  httplib::Server server;
  std::mutex jobs_mutex;
  std::map<int, std::shared_ptr<Job>> jobs;
  int next_job = 1;
  int bound_port = 0;

  std::shared_ptr<Job> JobOf(const httplib::Request& req) {
    const int id = IntegerOf(req.matches[1], "job", 1, 1 << 30);
    std::lock_guard<std::mutex> lock(jobs_mutex);
    const auto it = jobs.find(id);
    if (it == jobs.end()) throw BadRequest{404, "job", fmt::format("job {} does not exist", id)};
    return it->second;
  }

  static std::shared_ptr<Job> Done(std::shared_ptr<Job> job) {
    if (job->state != 1) throw BadRequest{409, "job", fmt::format("job {} is {}", job->id, job->state == 0 ? "still rendering" : "failed: " + job->error)};
    return job;
  }

  // Every handler: a BadRequest or an InputError is the client's, anything else ours.
  template <typename F>
  httplib::Server::Handler Guard(F&& f) {
    return [f](const httplib::Request& req, httplib::Response& res) {
      try {
        f(req, res);
      } catch (const BadRequest& b) {
        Reply(res, b.status, {{"error", b.message}, {"parameter", b.parameter}});
      } catch (const InputError& e) {
        Reply(res, 400, {{"error", e.what()}});
      } catch (const std::exception& e) {
        spdlog::error("serve: {} {}: {}", req.method, req.path, e.what());
        Reply(res, 500, {{"error", std::string("internal error: ") + e.what()}});
      }
    };
  }

  void Routes() {
    server.Get("/", [](const httplib::Request&, httplib::Response& res) { res.set_content(WebAsset("index.html"), "text/html; charset=utf-8"); });
    server.Get(R"(/(viewer\.js|viewer\.css))", [](const httplib::Request& req, httplib::Response& res) {
      const std::string name = req.matches[1];
      res.set_content(WebAsset(name), name.ends_with(".js") ? "text/javascript; charset=utf-8" : "text/css; charset=utf-8");
    });
    server.Get("/api/displays", Guard([](const httplib::Request&, httplib::Response& res) {
      nlohmann::json list = nlohmann::json::array();
      for (const std::string& name : DisplayPresetNames()) {
        const Display d = LoadDisplayPreset(name);
        list.push_back({{"name", name}, {"description", d.description()}, {"modules", d.num_modules()},
                        {"screen_mm", {d.screen_width_mm(), d.screen_height_mm()}}, {"observer_mm", {d.observer().x(), d.observer().y(), d.observer().z()}},
                        {"module_z_mm", d.module(0).centre().z()}});
      }
      Reply(res, 200, list);
    }));
    server.Get("/api/scenes", Guard([](const httplib::Request&, httplib::Response& res) { Reply(res, 200, BuiltinSceneNames()); }));
    server.Get("/api/jobs", Guard([this](const httplib::Request&, httplib::Response& res) {
      nlohmann::json list = nlohmann::json::array();
      std::lock_guard<std::mutex> lock(jobs_mutex);
      for (const auto& [id, job] : jobs) list.push_back(job->Status());
      Reply(res, 200, list);
    }));
    server.Post("/api/jobs", Guard([this](const httplib::Request& req, httplib::Response& res) {
      const std::string display_name = req.has_param("display") ? req.get_param_value("display") : "lfd72";
      const std::string scene_name = req.has_param("scene") ? req.get_param_value("scene") : "default";
      // Presets and built-in scenes only: a client names nothing on this machine's disk.
      const auto presets = DisplayPresetNames();
      if (std::find(presets.begin(), presets.end(), display_name) == presets.end()) {
        throw BadRequest{400, "display", fmt::format("display \"{:.40}\": expected one of the presets (GET /api/displays)", display_name)};
      }
      const auto scenes = BuiltinSceneNames();
      if (std::find(scenes.begin(), scenes.end(), scene_name) == scenes.end()) {
        throw BadRequest{400, "scene", fmt::format("scene \"{:.40}\": expected a built-in scene (GET /api/scenes)", scene_name)};
      }
      std::shared_ptr<Job> job;
      {
        std::lock_guard<std::mutex> lock(jobs_mutex);
        if (jobs.size() >= 64) throw BadRequest{429, "job", "64 jobs already; restart the server for more"};
        const int id = next_job++;
        job = std::make_shared<Job>(id, display_name, scene_name, LoadDisplayPreset(display_name), MakeBuiltinScene(scene_name),
                                    options.work / fmt::format("job_{:03d}", id));
        jobs[id] = job;
      }
      const int view_width = options.view_width;
      job->worker = std::thread([job, view_width] { job->Run(view_width); });
      Reply(res, 200, job->Status());
    }));
    server.Get(R"(/api/jobs/([^/]+))", Guard([this](const httplib::Request& req, httplib::Response& res) { Reply(res, 200, JobOf(req)->Status()); }));
    server.Get(R"(/api/jobs/([^/]+)/modules/([^/]+)\.png)", Guard([this](const httplib::Request& req, httplib::Response& res) {
      const auto job = JobOf(req);
      const int m = IntegerOf(req.matches[2], "module", 0, job->display.num_modules() - 1);
      if (m >= job->done) throw BadRequest{409, "module", fmt::format("module {} of job {} is not rendered yet", m, job->id)};
      std::lock_guard<std::mutex> lock(job->mutex);
      ReplyPng(res, job->images.images[static_cast<size_t>(m)]);
    }));
    server.Get(R"(/api/jobs/([^/]+)/depth/([^/]+)\.png)", Guard([this](const httplib::Request& req, httplib::Response& res) {
      const auto job = JobOf(req);
      const int m = IntegerOf(req.matches[2], "module", 0, job->display.num_modules() - 1);
      if (m >= job->done) throw BadRequest{409, "module", fmt::format("module {} of job {} is not rendered yet", m, job->id)};
      const double range = std::max(job->display.comfortable_front_mm(), job->display.comfortable_back_mm());
      std::lock_guard<std::mutex> lock(job->mutex);
      ReplyPng(res, DepthPicture(job->depth[static_cast<size_t>(m)], range, -range));
    }));
    // The emulated view from an eye (display mm); the eye defaults to the central observer.
    server.Get(R"(/api/jobs/([^/]+)/view\.png)", Guard([this](const httplib::Request& req, httplib::Response& res) {
      const auto job = Done(JobOf(req));
      const Eigen::Vector3d eye = EyeOf(req, job->display);
      Timer timer;
      const cv::Mat view = job->emulator->Render(job->images, eye).image;
      res.set_header("X-Lfd-View-Ms", fmt::format("{:.1f}", 1000 * timer.ElapsedSeconds()));
      ReplyPng(res, view);
    }));
    // What the same eye sees of the scene itself (the ray-traced truth), at the view's size.
    server.Get(R"(/api/jobs/([^/]+)/truth\.png)", Guard([this](const httplib::Request& req, httplib::Response& res) {
      const auto job = Done(JobOf(req));
      const Eigen::Vector3d eye = EyeOf(req, job->display);
      ReplyPng(res, RenderView(*job->tracer, job->display, eye, job->emulator->width(), job->emulator->height()).colour);
    }));
    // The view against the truth from the same eye: PSNR and SSIM.
    server.Get(R"(/api/jobs/([^/]+)/metrics)", Guard([this](const httplib::Request& req, httplib::Response& res) {
      const auto job = Done(JobOf(req));
      const Eigen::Vector3d eye = EyeOf(req, job->display);
      const cv::Mat view = job->emulator->Render(job->images, eye).image;
      const cv::Mat truth = RenderView(*job->tracer, job->display, eye, job->emulator->width(), job->emulator->height()).colour;
      const ImageMetrics m = CompareImages(view, truth);
      Reply(res, 200, {{"psnr_db", m.psnr_db}, {"ssim", m.ssim}, {"eye_mm", {eye.x(), eye.y(), eye.z()}}});
    }));
    server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
      if (res.status == 404 && res.body.empty()) Reply(res, 404, {{"error", fmt::format("no such path: {:.80}", req.path)}});
    });
  }
};

ViewerServer::ViewerServer(const ServeOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  impl_->options = options;
  if (impl_->options.work.empty()) {
    char pattern[] = "/tmp/lfd-serve-XXXXXX";
    LFD_REQUIRE(mkdtemp(pattern), "serve: cannot make a work folder in /tmp");
    impl_->options.work = pattern;
  } else {
    // The work folder is lfd's: empty, new, or one lfd wrote (its marker) — never a user's files.
    RequireReplaceableOutputFolder(impl_->options.work);
    std::filesystem::create_directories(impl_->options.work);
  }
  WriteFileAtomic(impl_->options.work / kOutputMarkerName, OutputMarkerText());
  impl_->Routes();
}

ViewerServer::~ViewerServer() {
  Stop();
  std::lock_guard<std::mutex> lock(impl_->jobs_mutex);
  for (auto& [id, job] : impl_->jobs) {
    job->cancel = true;
    if (job->worker.joinable()) job->worker.join();
  }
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
}

void ViewerServer::Serve() { impl_->server.listen_after_bind(); }
void ViewerServer::Stop() { impl_->server.stop(); }
int ViewerServer::port() const { return impl_->bound_port; }

}  // namespace lfd
