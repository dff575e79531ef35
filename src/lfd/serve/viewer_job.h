#pragma once
// One job of `lfd serve` (docs/api.md): module images for a display, made in the background
// from a built-in scene or a capture folder in the work folder — ray traced (the scene's exact
// light field), or converted from a capture (plain, thesis 2.7.3; all-in-focus, thesis 4.5.2)
// — with or without depth retargeting (thesis 4.4–4.5); a scene is captured first with a rig on
// the observer line. What a client then asks for (a module image, its depth, a camera's usage
// mask, the retargeting function and its plots, the emulated view, the ray-traced truth from
// any eye) is served from what the job keeps; only the eye changes per view.

#include <atomic>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "lfd/display/display.h"
#include "lfd/retarget/retarget_function.h"
#include "lfd/scene/renderers.h"

namespace lfd {

enum class JobMethod { kRayTraced, kPlain, kAllInFocus };
// "ray-traced", "plain", "all-in-focus".
const char* JobMethodName(JobMethod method);
std::optional<JobMethod> ParseJobMethod(const std::string& name);

struct JobRequest {
  std::string display = "lfd72";         // a preset
  std::string scene = "default";         // a built-in scene; empty when `capture` is given
  std::string capture;                   // a capture folder as the client named it (relative to the work folder)
  std::filesystem::path capture_folder;  // … resolved inside the work folder
  std::string rig = "linear18";          // the rig preset a scene is captured with (plain, all-in-focus)
  JobMethod method = JobMethod::kRayTraced;
  RetargetMode retarget = RetargetMode::kNone;
  // Rays a pixel side in the scene's ray-traced pictures: the capture, the module images of
  // ray-traced jobs and the truth (renderers.h PixelSampling).
  int pixel_samples = PixelSampling::kGroundTruthPerAxis;
};

class ViewerJob {
 public:
  // Writes only under `folder`. `view_width` 0: views at the display's 2D-equivalent size.
  ViewerJob(int id, const JobRequest& request, std::filesystem::path folder, int view_width);
  ~ViewerJob();  // cancels and waits for the work
  ViewerJob(const ViewerJob&) = delete;
  ViewerJob& operator=(const ViewerJob&) = delete;

  void Start();   // the work, on its own thread
  void Cancel();  // stops after the module being made
  int id() const { return id_; }
  int modules() const;
  const Display& display() const;
  nlohmann::json Status() const;

  // Each throws ApiError (lfd/serve/api_error.h): 400 for a bad index, 409 while the thing
  // asked for is not made yet or the job has none (no depth for plain, no truth for a capture
  // folder, no retargeting for none).
  cv::Mat ModuleImage(int module) const;
  cv::Mat DepthMap(int module) const;        // a picture: turbo over ± the comfortable depth
  cv::Mat UsageMask(int camera) const;       // 255 where plain conversion reads the camera's pixel
  nlohmann::json Retargeting() const;        // `lfd retarget analyze`'s JSON
  cv::Mat RetargetCurves() const;            // the function against linear and log
  cv::Mat RetargetHistograms() const;        // the scene's depth before and after
  struct View {
    cv::Mat image;
    double milliseconds = 0;
  };
  View EmulatedView(const Eigen::Vector3d& eye) const;
  cv::Mat Truth(const Eigen::Vector3d& eye) const;  // the ray-traced view through the screen

 private:
  struct State;
  void Run();
  const State& Done() const;  // ApiError 409 unless the job is done

  int id_;
  std::unique_ptr<State> s_;
};

}  // namespace lfd
