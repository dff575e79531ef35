// lfd emulate (what an eye sees on the display) and lfd compare (PSNR, SSIM, RMSE).
#include <cmath>
#include <cstdio>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "lfd/cli/commands.h"
#include "lfd/cli/retarget_setup.h"
#include "lfd/display/display_json.h"
#include "lfd/emulate/blur_model.h"
#include "lfd/emulate/emulator.h"
#include "lfd/emulate/metrics.h"
#include "lfd/emulate/observer_eyes.h"
#include "lfd/emulate/video_writer.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/renderers.h"
#include "lfd/scene/scene_json.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/log.h"
#include "lfd/util/progress.h"
#include "lfd/util/timer.h"

namespace lfd::cli {

namespace {

struct EmulateOptions {
  std::string display;
  std::string modules_folder;  // module images (optical model)
  std::string eye;             // x,y,z in display mm; empty: the central observer
  std::string out;             // PNG; with sweep_eyes an .mp4 file or a folder
  std::string model = "optical";
  std::string scene;           // for the blur model
  std::string kernel = "gaussian";
  std::string blur_axes = "both";
  std::string retarget = "none", retarget_options;  // blur model: the scene as retargeted
  int width = 0, height = 0;   // 0: the 2D-equivalent size
  int sweep_eyes = 0;          // > 0: that many eyes along the observer line
  bool any_display = false;    // module images made for another display of the same modules
  double kernel_width = 0.0;   // in angular resolutions; 0: the display's
};

void RunEmulate(const EmulateOptions& o) {
  ScopedTimer timer("emulate");
  const bool optical = o.model == "optical";
  if (optical && o.modules_folder.empty()) throw UsageError("emulate --model optical needs --modules DIR");
  if (!optical && o.scene.empty()) throw UsageError("emulate --model blur needs --scene S");
  if (o.sweep_eyes > 0 && !o.eye.empty()) throw UsageError("give --eye or --sweep, not both");
  const bool to_video = o.sweep_eyes > 0 && o.out.ends_with(".mp4");
  if (o.sweep_eyes == 0) RequireExtension("--out", o.out, ".png");
  if (o.sweep_eyes > 0 && !to_video) RequireReplaceableOutputFolder(o.out, output_kind::kEmulatedViews);
  const Display d = LoadDisplay(o.display);
  EmulatorOptions options;
  options.width = o.width > 0 ? o.width : (o.height > 0 ? d.equivalent_width() : 0);
  options.height = o.height > 0 ? o.height : (o.width > 0 ? d.equivalent_height() : 0);
  options.kernel = o.kernel == "triangle" ? DiffusionKernel::kTriangle : DiffusionKernel::kGaussian;
  options.kernel_width = o.kernel_width;
  const Emulator emulator(d, options);
  const std::vector<Eigen::Vector3d> eyes =
      o.sweep_eyes > 0 ? ObserverLineEyes(d, o.sweep_eyes)
                       : std::vector<Eigen::Vector3d>{o.eye.empty() ? d.observer() : ParseEye("--eye", o.eye)};
  ModuleImages images;
  if (optical) images = LoadModuleImages(o.modules_folder, d, o.any_display);
  std::optional<Scene> scene;
  std::optional<RayTracer> tracer;
  std::optional<SceneRetarget> retarget;
  if (!optical) {
    scene = LoadScene(o.scene);
    retarget = RetargetScene(*scene, d, ParseRetargetChoice(o.retarget, o.retarget_options));
    tracer.emplace(*scene, retarget->retarget() ? PlacedFromWorld(*scene, d) : DisplayFromWorld(*scene, d));
  }
  auto render = [&](const Eigen::Vector3d& eye) {
    if (optical) return emulator.Render(images, eye).image;
    const RenderedImage view =
        RenderView(*tracer, d, eye, emulator.width(), emulator.height(), RetargetedTracing{retarget->retarget()},
                   PixelSampling::GroundTruth());
    BlurModelOptions blur;
    blur.horizontal_only = o.blur_axes == "horizontal";
    return ApplyDepthBlur(view.colour, view.depth, d, blur);
  };
  if (o.sweep_eyes == 0) {
    WritePng(o.out, render(eyes[0]));
    spdlog::info("wrote {} ({}×{}, eye {:.0f},{:.0f},{:.0f} mm)", o.out, emulator.width(), emulator.height(),
                 eyes[0].x(), eyes[0].y(), eyes[0].z());
    return;
  }
  ProgressReporter progress("emulate", static_cast<int64_t>(eyes.size()));
  std::vector<cv::Mat> frames;
  std::optional<StagingFolder> folder;
  if (!to_video) folder.emplace(o.out, output_kind::kEmulatedViews);
  for (size_t i = 0; i < eyes.size(); ++i) {
    cv::Mat frame = render(eyes[i]);
    if (to_video) {
      frames.push_back(std::move(frame));
    } else {
      WritePng(folder->path() / fmt::format("eye_{:03d}.png", i), frame);
    }
    progress.Advance();
  }
  progress.Done();
  if (to_video) {
    WriteMp4(o.out, frames, 25.0);
  } else {
    folder->Commit();
  }
  spdlog::info("wrote {} ({} eyes from x = {:.0f} to {:.0f} mm)", o.out, eyes.size(), eyes.front().x(), eyes.back().x());
}

struct CompareOptions {
  std::string reference, compared;
  std::string mask;  // non-zero = evaluated
  bool json = false;
};

void RunCompare(const CompareOptions& o) {
  const cv::Mat a = ReadImage(o.reference, cv::IMREAD_COLOR), b = ReadImage(o.compared, cv::IMREAD_COLOR);
  if (a.size() != b.size()) {
    ThrowInputError("{} is {}×{} but {} is {}×{}; expected the same size", o.reference, a.cols, a.rows, o.compared,
                    b.cols, b.rows);
  }
  const cv::Mat mask = o.mask.empty() ? cv::Mat() : ReadImage(o.mask, cv::IMREAD_GRAYSCALE);
  if (!mask.empty() && mask.size() != a.size()) {
    ThrowInputError("{}: mask is {}×{}, expected {}×{}", o.mask, mask.cols, mask.rows, a.cols, a.rows);
  }
  const ImageMetrics m = CompareImages(a, b, mask);
  if (o.json) {
    std::printf("%s\n", nlohmann::json({{"psnr", m.psnr_db}, {"ssim", m.ssim}, {"rmse", m.rmse}}).dump(2).c_str());
  } else {
    std::printf("PSNR %.2f dB  SSIM %.4f  RMSE %.3f\n", m.psnr_db, m.ssim, m.rmse);
  }
}

}  // namespace

void AddEmulateCommands(CLI::App& app) {
  auto o = std::make_shared<EmulateOptions>();
  CLI::App* emulate = app.add_subcommand("emulate", "Show what an eye in front of the display sees");
  emulate->add_option("--display", o->display, "Display preset or JSON file")->required();
  emulate->add_option("--modules", o->modules_folder, "Folder of module images (optical model)");
  emulate->add_flag("--any-display", o->any_display,
                    "Show module images made for another display of the same modules (e.g. for a display's design or calibration) "
                    "through this one");
  emulate->add_option("--eye", o->eye, "Eye position x,y,z in display mm (default: the central observer)");
  emulate->add_option("--out", o->out, "Output PNG; with --sweep an .mp4 file or a folder")->required();
  emulate->add_option("--sweep", o->sweep_eyes, "Render N eyes along the observer line (a parallax animation)")
      ->check(CLI::Range(2, 1000));
  emulate->add_option("--model", o->model, "optical: blend the module images through the screen's diffusion; "
                                           "blur: the thesis' s(z) blur of a pinhole view (needs --scene)")
      ->check(CLI::IsMember({"optical", "blur"}))
      ->capture_default_str();
  emulate->add_option("--scene", o->scene, "Scene for --model blur");
  AddRetargetOptions(emulate, &o->retarget, &o->retarget_options);
  emulate->add_option("--blur-axes", o->blur_axes, "Blur model: both axes (the thesis) or horizontal only (HPO)")
      ->check(CLI::IsMember({"both", "horizontal"}))
      ->capture_default_str();
  emulate->add_option("--kernel", o->kernel, "Diffusion kernel")->check(CLI::IsMember({"gaussian", "triangle"}))
      ->capture_default_str();
  emulate->add_option("--kernel-width", o->kernel_width,
                      "Kernel width in angular resolutions (Gaussian FWHM or triangle half-width; default: the "
                      "display's diffusion, 1)");
  emulate->add_option("--width", o->width, "Output width (default: the 2D-equivalent width)")->check(CLI::Range(1, 16384));
  emulate->add_option("--height", o->height, "Output height (default: the 2D-equivalent height)")->check(CLI::Range(1, 16384));
  emulate->callback([o] { RunEmulate(*o); });

  auto c = std::make_shared<CompareOptions>();
  CLI::App* compare = app.add_subcommand("compare", "PSNR, SSIM and RMSE between two images");
  compare->add_option("a", c->reference, "Reference image")->required();
  compare->add_option("b", c->compared, "Compared image")->required();
  compare->add_option("--mask", c->mask, "Mask image (non-zero = evaluated)");
  compare->add_flag("--json", c->json, "Print one JSON object");
  compare->callback([c] { RunCompare(*c); });
}

}  // namespace lfd::cli
