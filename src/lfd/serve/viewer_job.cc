#include "lfd/serve/viewer_job.h"

#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/emulate/emulator.h"
#include "lfd/emulate/module_images.h"
#include "lfd/lightfield/all_in_focus.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/retarget/retarget_plots.h"
#include "lfd/emulate/scene_retarget.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/renderers.h"
#include "lfd/serve/api_error.h"
#include "lfd/transmit/usage_masks.h"
#include "lfd/util/depth_picture.h"
#include "lfd/util/error.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/timer.h"

namespace lfd {

const char* JobMethodName(JobMethod method) {
  switch (method) {
    case JobMethod::kRayTraced: return "ray-traced";
    case JobMethod::kPlain: return "plain";
    case JobMethod::kAllInFocus: return "all-in-focus";
  }
  return "?";
}

std::optional<JobMethod> ParseJobMethod(const std::string& name) {
  for (JobMethod m : {JobMethod::kRayTraced, JobMethod::kPlain, JobMethod::kAllInFocus}) {
    if (name == JobMethodName(m)) return m;
  }
  return std::nullopt;
}

enum class JobState { kRunning, kDone, kFailed };

struct ViewerJob::State {
  State(const JobRequest& r, std::filesystem::path f, int w)
      : request(r), folder(std::move(f)), view_width(w), display(LoadDisplayPreset(r.display)) {}

  JobRequest request;
  std::filesystem::path folder;
  int view_width = 0;
  Display display;
  std::optional<Scene> scene;  // none for a capture folder
  RetargetOptions retarget_options;

  std::atomic<JobState> state{JobState::kRunning};
  std::atomic<int> modules_done{0};
  std::atomic<bool> cancel{false};
  std::thread worker;

  // Written by the work while it runs (under `mutex`); read-only once done.
  mutable std::mutex mutex;
  std::string stage = "queued", error;
  ModuleImages images;
  std::vector<cv::Mat> depth;  // empty: the method finds none (plain)
  std::optional<CaptureFolder> capture;  // what a conversion read
  Sim3d plain_from_world;                // … and where plain conversion puts its world
  mutable std::once_flag masks_once;
  mutable UsageMasks masks;  // per camera (Masks())
  std::optional<RetargetRanges> ranges;
  std::optional<RetargetResult> retarget;  // with the saliency measured, whatever the mode
  std::unique_ptr<RayTracer> truth_tracer;
  RetargetedTracing truth_retargeting;
  std::unique_ptr<Emulator> emulator;
  mutable nlohmann::json seconds = nlohmann::json::object();  // per stage

  void Stage(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex);
    stage = name;
  }
  void Took(const char* name, double s) const {
    std::lock_guard<std::mutex> lock(mutex);
    seconds[name] = s;
  }
  void Keep(int m, cv::Mat colour, cv::Mat depth_map) {
    WritePng(folder / fmt::format("module_{:03d}.png", m), colour);
    std::lock_guard<std::mutex> lock(mutex);
    images.images[static_cast<size_t>(m)] = std::move(colour);
    if (!depth_map.empty()) depth[static_cast<size_t>(m)] = std::move(depth_map);
    ++modules_done;
  }
  void ThrowIfCancelled() const {
    if (cancel) throw InputError("cancelled: the server is stopping");
  }

  // The retargeting function of the mode, keeping the saliency whatever the mode (the
  // histogram plots need it; the function only for adaptive).
  void Retarget(const RetargetRanges& r, const DepthSaliency& saliency) {
    RetargetResult result = MakeRetarget(request.retarget, display, r, saliency, retarget_options);
    result.saliency = saliency;
    ranges = r;
    retarget = std::move(result);
    WriteJsonFile(folder / "retarget.json", retarget->retarget.ToJson());
  }

  void RayTrace() {
    const Scene& s = *scene;
    if (request.retarget != RetargetMode::kNone) {
      Stage("measuring saliency");
      Timer timer;
      // One tracer in the placed frame: the saliency views, the module images, the truth.
      truth_tracer = std::make_unique<RayTracer>(s, PlacedFromWorld(s, display), 0);
      const RetargetRanges r = SceneRetargetRanges(s, display);
      Retarget(r, SceneSaliency(*truth_tracer, display, r, retarget_options.saliency));
      truth_retargeting.retarget = &retarget->retarget;
      Took("retargeting", timer.ElapsedSeconds());
    } else {
      truth_tracer = std::make_unique<RayTracer>(s, DisplayFromWorld(s, display), 0);
    }
    Stage("ray tracing the module images");
    Timer timer;
    for (int m = 0; m < display.num_modules(); ++m) {
      ThrowIfCancelled();
      RenderedImage r = RenderModule(*truth_tracer, display, m, truth_retargeting, PixelSampling{request.pixel_samples});
      Keep(m, std::move(r.colour), std::move(r.depth));
    }
    Took("modules", timer.ElapsedSeconds());
  }

  void Convert() {
    Timer timer;
    std::filesystem::path capture_folder = request.capture_folder;
    std::string capture_name = request.capture;
    if (scene) {
      Stage(fmt::format("capturing the scene with {}", request.rig));
      capture_folder = folder / "capture";
      capture_name = "the scene's capture";
      WriteRigCapture(*scene, PlaceRigOnObserverLine(LoadRigPreset(request.rig), *scene, display), 1, capture_folder,
                      PixelSampling{request.pixel_samples});
      Took("capture", timer.ElapsedSeconds());
    }
    ThrowIfCancelled();
    const CaptureFolder capture = OpenCapture(capture_folder);
    const std::vector<cv::Mat> frame = ReadCaptureFrame(capture, 0);
    CheckCameraImages(capture.rig, frame);
    const Sim3d display_from_world = CaptureDisplayFromWorld(capture, display);
    ConversionGeometry geometry{&display, &capture.rig, display_from_world};
    const AllInFocusOptions aif_options;
    if (request.retarget != RetargetMode::kNone) {
      Stage("measuring saliency");
      timer.Restart();
      const CaptureRetargetGeometry g = CaptureRetargetGeometryOf(display, capture, capture_name);
      Retarget(g.ranges, MeasureSaliency(CaptureSaliencyViews(g, frame, aif_options.sweep), g.ranges.scene_far,
                                         g.ranges.scene_near, display.observer().z(), retarget_options.saliency));
      geometry.display_from_world = g.placed_from_world;
      if (scene) {
        truth_tracer = std::make_unique<RayTracer>(*scene, g.placed_from_world, 0);
        truth_retargeting.retarget = &retarget->retarget;
      }
      Took("retargeting", timer.ElapsedSeconds());
    } else if (scene) {
      truth_tracer = std::make_unique<RayTracer>(*scene, display_from_world, 0);
    }
    ThrowIfCancelled();
    Stage(fmt::format("{} conversion", JobMethodName(request.method)));
    timer.Restart();
    if (request.method == JobMethod::kPlain) {
      // A table per module, so that progress and the first module images come at once and only
      // one module's table is held (the whole display's: 415 MB on lfd72, 5.4 s against 6.5 s).
      for (int m = 0; m < display.num_modules(); ++m) {
        ThrowIfCancelled();
        const ConversionTable table = ConversionTable::Build(geometry, m, m + 1);
        cv::Mat image;
        GatherPlan(table, capture.rig).Convert(m, frame, &image);
        Keep(m, std::move(image), cv::Mat());
      }
    } else {
      AllInFocusConverter converter(geometry, 0, display.num_modules(), aif_options, AllInFocusConverter::Plans::kPerCall);
      converter.Prepare(frame);
      if (retarget) converter.SetRetarget(retarget->retarget);
      DepthSweepResult r;
      for (int m = 0; m < display.num_modules(); ++m) {
        ThrowIfCancelled();
        converter.Convert(m, &r);
        Keep(m, r.colour.clone(), r.depth.clone());
      }
    }
    Took("conversion", timer.ElapsedSeconds());
    std::lock_guard<std::mutex> lock(mutex);
    this->capture = capture;
    plain_from_world = display_from_world;
  }

  // The plain conversion's usage masks, made on the first request (their own pass over every
  // module pixel, seconds on lfd72): they matter to the toggle, not to the views.
  const UsageMasks& Masks() const {
    std::call_once(masks_once, [this] {
      Timer timer;
      masks = ComputeUsageMasks(EntryComputer({&display, &capture->rig, plain_from_world}), display, capture->rig, 0,
                                display.num_modules());
      Took("usage_masks", timer.ElapsedSeconds());
    });
    return masks;
  }
};

ViewerJob::ViewerJob(int id, const JobRequest& request, std::filesystem::path folder, int view_width)
    : id_(id), s_(std::make_unique<State>(request, std::move(folder), view_width)) {
  if (!request.scene.empty()) s_->scene = MakeBuiltinScene(request.scene);
  s_->images.images.resize(static_cast<size_t>(s_->display.num_modules()));
  if (request.method != JobMethod::kPlain) s_->depth.resize(static_cast<size_t>(s_->display.num_modules()));
}

ViewerJob::~ViewerJob() {
  Cancel();
  if (s_->worker.joinable()) s_->worker.join();
}

void ViewerJob::Start() {
  s_->worker = std::thread([this] { Run(); });
}

void ViewerJob::Cancel() { s_->cancel = true; }

int ViewerJob::modules() const { return s_->display.num_modules(); }
const Display& ViewerJob::display() const { return s_->display; }

void ViewerJob::Run() {
  State& s = *s_;
  try {
    std::filesystem::create_directories(s.folder);
    if (s.request.method == JobMethod::kRayTraced) {
      s.RayTrace();
    } else {
      s.Convert();
    }
    EmulatorOptions o;
    if (s.view_width > 0) {
      o.width = s.view_width;
      o.height = static_cast<int>(std::lround(s.view_width * s.display.screen_height_mm() / s.display.screen_width_mm()));
    }
    s.emulator = std::make_unique<Emulator>(s.display, o);
    s.Stage("done");
    s.state = JobState::kDone;
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.error = e.what();
    s.stage = "failed";
    s.state = JobState::kFailed;
  }
}

nlohmann::json ViewerJob::Status() const {
  const State& s = *s_;
  static const char* states[] = {"running", "done", "failed"};
  const JobState state = s.state.load();
  const JobRequest& q = s.request;
  nlohmann::json j = {{"job", id_},
                      {"display", q.display},
                      {"method", JobMethodName(q.method)},
                      {"retarget", RetargetModeName(q.retarget)},
                      {"state", states[static_cast<int>(state)]},
                      {"modules_done", s.modules_done.load()},
                      {"modules", s.display.num_modules()},
                      {"has_depth", !s.depth.empty()},
                      {"has_truth", s.scene.has_value()}};
  if (s.scene) j["scene"] = q.scene;
  if (!q.capture.empty()) j["capture"] = q.capture;
  if (s.scene && q.method != JobMethod::kRayTraced) j["rig"] = q.rig;
  if (s.scene) j["pixel_samples"] = q.pixel_samples * q.pixel_samples;
  std::lock_guard<std::mutex> lock(s.mutex);
  j["stage"] = s.stage;
  j["seconds"] = s.seconds;
  if (s.capture) j["cameras"] = s.capture->rig.cameras.size();
  if (state == JobState::kFailed) j["error"] = s.error;
  return j;
}

const ViewerJob::State& ViewerJob::Done() const {
  const JobState state = s_->state.load();
  if (state == JobState::kDone) return *s_;
  std::lock_guard<std::mutex> lock(s_->mutex);
  throw ApiError{409, "job", fmt::format("job {} is {}", id_, state == JobState::kRunning ? "still running (" + s_->stage + ")" : "failed: " + s_->error)};
}

namespace {

int CheckedIndex(int index, int count, const char* what) {
  if (index < 0 || index >= count) throw ApiError{400, what, fmt::format("{} {}: expected 0…{}", what, index, count - 1)};
  return index;
}

}  // namespace

cv::Mat ViewerJob::ModuleImage(int module) const {
  const State& s = *s_;
  CheckedIndex(module, modules(), "module");
  std::lock_guard<std::mutex> lock(s.mutex);
  const cv::Mat& image = s.images.images[static_cast<size_t>(module)];
  if (image.empty()) throw ApiError{409, "module", fmt::format("module {} of job {} is not made yet", module, id_)};
  return image;
}

cv::Mat ViewerJob::DepthMap(int module) const {
  const State& s = *s_;
  CheckedIndex(module, modules(), "module");
  if (s.depth.empty()) throw ApiError{409, "module", fmt::format("job {} is a plain conversion: it finds no depth", id_)};
  const double range = std::max(s.display.comfortable_front_mm(), s.display.comfortable_back_mm());
  std::lock_guard<std::mutex> lock(s.mutex);
  const cv::Mat& depth = s.depth[static_cast<size_t>(module)];
  if (depth.empty()) throw ApiError{409, "module", fmt::format("module {} of job {} is not made yet", module, id_)};
  return DepthPicture(depth, range, -range);
}

cv::Mat ViewerJob::UsageMask(int camera) const {
  const State& s = Done();
  if (!s.capture) throw ApiError{409, "job", fmt::format("job {} is ray traced: it reads no cameras", id_)};
  return s.Masks().masks[static_cast<size_t>(CheckedIndex(camera, static_cast<int>(s.capture->rig.cameras.size()), "camera"))];
}

namespace {
const RetargetResult& RetargetOf(const std::optional<RetargetResult>& r, int id) {
  if (!r) throw ApiError{409, "job", fmt::format("job {} has no retargeting (retarget=none)", id)};
  return *r;
}
}  // namespace

nlohmann::json ViewerJob::Retargeting() const {
  const State& s = Done();
  return RetargetAnalysisJson(s.request.retarget, *s.ranges, RetargetOf(s.retarget, id_), s.retarget_options.saliency.clusters);
}

cv::Mat ViewerJob::RetargetCurves() const {
  const State& s = Done();
  const RetargetResult& r = RetargetOf(s.retarget, id_);
  std::vector<NamedRetarget> curves = {{RetargetModeName(s.request.retarget), r.retarget}};
  for (RetargetMode m : {RetargetMode::kLinear, RetargetMode::kLog}) {
    if (m != s.request.retarget) curves.push_back({RetargetModeName(m), MakeRetarget(m, s.display, *s.ranges, std::nullopt, s.retarget_options).retarget});
  }
  return PlotRetargetCurves(*s.ranges, curves, &*r.saliency);
}

cv::Mat ViewerJob::RetargetHistograms() const {
  const State& s = Done();
  const RetargetResult& r = RetargetOf(s.retarget, id_);
  return PlotDepthHistograms(*s.ranges, *r.saliency, {{RetargetModeName(s.request.retarget), r.retarget}});
}

ViewerJob::View ViewerJob::EmulatedView(const Eigen::Vector3d& eye) const {
  const State& s = Done();
  Timer timer;
  View v;
  v.image = s.emulator->Render(s.images, eye).image;
  v.milliseconds = 1000 * timer.ElapsedSeconds();
  return v;
}

cv::Mat ViewerJob::Truth(const Eigen::Vector3d& eye) const {
  const State& s = Done();
  if (!s.truth_tracer) {
    throw ApiError{409, "job", fmt::format("job {} converts the capture folder {}: there is no scene to ray-trace", id_, s.request.capture)};
  }
  return RenderView(*s.truth_tracer, s.display, eye, s.emulator->width(), s.emulator->height(), s.truth_retargeting,
                    PixelSampling{s.request.pixel_samples})
      .colour;
}

}  // namespace lfd
