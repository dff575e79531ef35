// lfd emulate (what an eye sees on the display) and lfd compare (PSNR, SSIM, RMSE).
#include <cmath>
#include <cstdio>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "lfd/cli/commands.h"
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
#include "lfd/util/file_io.h"
#include "lfd/util/image_io.h"
#include "lfd/util/log.h"
#include "lfd/util/progress.h"
#include "lfd/util/timer.h"

namespace lfd::cli {

void AddEmulateCommands(CLI::App& app) {
  struct Args {
    std::string display, modules, eye, out, model = "optical", scene, kernel = "gaussian", blur_axes = "both";
    int width = 0, height = 0, sweep = 0;
    double kernel_width = 0.0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* emulate = app.add_subcommand("emulate", "Show what an eye in front of the display sees");
  emulate->add_option("--display", a->display, "Display preset or JSON file")->required();
  emulate->add_option("--modules", a->modules, "Folder of module images (optical model)");
  emulate->add_option("--eye", a->eye, "Eye position x,y,z in display mm (default: the central observer)");
  emulate->add_option("--out", a->out, "Output PNG; with --sweep an .mp4 file or a folder")->required();
  emulate->add_option("--sweep", a->sweep, "Render N eyes along the observer line (a parallax animation)")
      ->check(CLI::Range(2, 1000));
  emulate->add_option("--model", a->model, "optical: blend the module images through the screen's diffusion; "
                                           "blur: the thesis' s(z) blur of a pinhole view (needs --scene)")
      ->check(CLI::IsMember({"optical", "blur"}))
      ->capture_default_str();
  emulate->add_option("--scene", a->scene, "Scene for --model blur");
  emulate->add_option("--blur-axes", a->blur_axes, "Blur model: both axes (the thesis) or horizontal only (HPO)")
      ->check(CLI::IsMember({"both", "horizontal"}))
      ->capture_default_str();
  emulate->add_option("--kernel", a->kernel, "Diffusion kernel")->check(CLI::IsMember({"gaussian", "triangle"}))
      ->capture_default_str();
  emulate->add_option("--kernel-width", a->kernel_width,
                      "Kernel width in angular resolutions (Gaussian FWHM or triangle half-width; default: the "
                      "display's diffusion, 1)");
  emulate->add_option("--width", a->width, "Output width (default: the 2D-equivalent width)")->check(CLI::Range(1, 16384));
  emulate->add_option("--height", a->height, "Output height (default: the 2D-equivalent height)")->check(CLI::Range(1, 16384));
  emulate->callback([a] {
    ScopedTimer timer("emulate");
    const bool optical = a->model == "optical";
    if (optical && a->modules.empty()) throw UsageError("emulate --model optical needs --modules DIR");
    if (!optical && a->scene.empty()) throw UsageError("emulate --model blur needs --scene S");
    if (a->sweep > 0 && !a->eye.empty()) throw UsageError("give --eye or --sweep, not both");
    const bool to_video = a->sweep > 0 && a->out.ends_with(".mp4");
    if (a->sweep == 0) RequireExtension("--out", a->out, ".png");
    if (a->sweep > 0 && !to_video) RequireReplaceableOutputFolder(a->out);
    const Display d = LoadDisplay(a->display);
    EmulatorOptions options;
    options.width = a->width > 0 ? a->width : (a->height > 0 ? d.equivalent_width() : 0);
    options.height = a->height > 0 ? a->height : (a->width > 0 ? d.equivalent_height() : 0);
    options.kernel = a->kernel == "triangle" ? DiffusionKernel::kTriangle : DiffusionKernel::kGaussian;
    options.kernel_width = a->kernel_width;
    const Emulator emulator(d, options);
    const std::vector<Eigen::Vector3d> eyes =
        a->sweep > 0 ? ObserverLineEyes(d, a->sweep)
                     : std::vector<Eigen::Vector3d>{a->eye.empty() ? d.observer() : ParseVector3("--eye", a->eye)};
    ModuleImages images;
    if (optical) images = LoadModuleImages(a->modules, d);
    std::optional<Scene> scene;
    std::optional<RayTracer> tracer;
    if (!optical) {
      scene = LoadScene(a->scene);
      tracer.emplace(*scene, DisplayFromWorld(*scene, d));
    }
    auto render = [&](const Eigen::Vector3d& eye) {
      if (optical) return emulator.Render(images, eye).image;
      const RenderedImage view = RenderView(*tracer, d, eye, emulator.width(), emulator.height());
      BlurModelOptions blur;
      blur.horizontal_only = a->blur_axes == "horizontal";
      return ApplyDepthBlur(view.colour, view.depth, d, blur);
    };
    if (a->sweep == 0) {
      WritePng(a->out, render(eyes[0]));
      spdlog::info("wrote {} ({}×{}, eye {:.0f},{:.0f},{:.0f} mm)", a->out, emulator.width(), emulator.height(),
                   eyes[0].x(), eyes[0].y(), eyes[0].z());
      return;
    }
    ProgressReporter progress("emulate", static_cast<int64_t>(eyes.size()));
    std::vector<cv::Mat> frames;
    std::optional<StagingFolder> folder;
    if (!to_video) folder.emplace(a->out);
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
      WriteMp4(a->out, frames, 25.0);
    } else {
      folder->Commit();
    }
    spdlog::info("wrote {} ({} eyes from x = {:.0f} to {:.0f} mm)", a->out, eyes.size(), eyes.front().x(), eyes.back().x());
  });

  struct CompareArgs {
    std::string a, b, mask;
    bool json = false;
  };
  auto c = std::make_shared<CompareArgs>();
  CLI::App* compare = app.add_subcommand("compare", "PSNR, SSIM and RMSE between two images");
  compare->add_option("a", c->a, "Reference image")->required();
  compare->add_option("b", c->b, "Compared image")->required();
  compare->add_option("--mask", c->mask, "Mask image (non-zero = evaluated)");
  compare->add_flag("--json", c->json, "Print one JSON object");
  compare->callback([c] {
    const cv::Mat a = ReadImage(c->a, cv::IMREAD_COLOR), b = ReadImage(c->b, cv::IMREAD_COLOR);
    if (a.size() != b.size()) {
      ThrowInputError("{} is {}×{} but {} is {}×{}; expected the same size", c->a, a.cols, a.rows, c->b, b.cols, b.rows);
    }
    const cv::Mat mask = c->mask.empty() ? cv::Mat() : ReadImage(c->mask, cv::IMREAD_GRAYSCALE);
    if (!mask.empty() && mask.size() != a.size()) {
      ThrowInputError("{}: mask is {}×{}, expected {}×{}", c->mask, mask.cols, mask.rows, a.cols, a.rows);
    }
    const ImageMetrics m = CompareImages(a, b, mask);
    if (c->json) {
      std::printf("%s\n", nlohmann::json({{"psnr", m.psnr_db}, {"ssim", m.ssim}, {"rmse", m.rmse}}).dump(2).c_str());
    } else {
      std::printf("PSNR %.2f dB  SSIM %.4f  RMSE %.3f\n", m.psnr_db, m.ssim, m.rmse);
    }
  });
}

}  // namespace lfd::cli
