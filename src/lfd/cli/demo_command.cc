// lfd demo: the main job on the built-in default. Today: the 72-inch display's summary and
// geometry plot, the ray-traced linear18 capture of the default scene, the display's module
// images, a pinhole view from the central observer, five emulated eyes beside their pinhole
// views with PSNR/SSIM, and the parallax animation; later issues grow it into the whole
// pipeline (conversion, emulation, retargeting, transmission).
#include <cstdio>
#include <filesystem>
#include <memory>

#include <opencv2/core.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/display/display_plot.h"
#include "lfd/display/display_summary.h"
#include "lfd/emulate/emulator.h"
#include "lfd/emulate/metrics.h"
#include "lfd/emulate/module_images.h"
#include "lfd/emulate/observer_eyes.h"
#include "lfd/emulate/video_writer.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/image_io.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/scene_json.h"
#include "lfd/util/file_io.h"
#include "lfd/util/json.h"
#include "lfd/util/log.h"
#include "lfd/util/timer.h"

namespace lfd::cli {

void AddDemoCommand(CLI::App& app) {
  struct Args {
    std::string out = "out/demo", display = "lfd72", scene = "default", rig = "linear18";
  };
  auto args = std::make_shared<Args>();
  CLI::App* demo = app.add_subcommand("demo", "Run the main job on the built-in default display and scene");
  demo->add_option("--out", args->out, "Output folder")->capture_default_str();
  demo->add_option("--display", args->display, "Display preset or JSON file")->capture_default_str();
  demo->add_option("--scene", args->scene, "Scene")->capture_default_str();
  demo->add_option("--rig", args->rig, "Capture rig preset or JSON file")->capture_default_str();
  demo->callback([args] {
    const std::filesystem::path dir(args->out);
    const Display d = LoadDisplay(args->display);
    std::printf("%s", DisplaySummaryText(d).c_str());
    WriteJsonFile(dir / "display.json", DisplaySummaryJson(d));
    WriteFileAtomic(dir / "display.txt", DisplaySummaryText(d));
    WriteDisplayPlot(d, dir / "display_geometry.png");

    const Scene scene = LoadScene(args->scene);
    std::printf("\n%s", SceneSummaryText(scene).c_str());
    nlohmann::json summary = {{"display", DisplaySummaryJson(d)}, {"scene", SceneSummaryJson(scene)}};

    Timer timer;
    const Rig rig = PlaceRigInScene(LoadRig(args->rig), scene);
    WriteRigCapture(scene, rig, 1, dir / "capture");
    const double capture_s = timer.ElapsedSeconds();
    summary["capture"] = {{"rig", rig.name}, {"cameras", rig.cameras.size()}, {"frames", 1},
                          {"folder", "capture"}, {"seconds", capture_s}};

    timer.Restart();
    WriteDisplayRender(scene, d, 0, d.num_modules(), dir / "modules");
    const double modules_s = timer.ElapsedSeconds();
    double rays = 0;
    for (int m = 0; m < d.num_modules(); ++m) rays += 1.0 * d.module(m).width() * d.module(m).height();
    summary["module_images"] = {{"modules", d.num_modules()}, {"rays", rays}, {"folder", "modules"},
                                {"seconds_including_file_writes", modules_s}};

    WriteEyeView(scene, d, d.observer(), d.equivalent_width(), d.equivalent_height(), dir / "view_centre.png",
                 dir / "view_centre.depth.pfm");

    // What five eyes along the observer line see on the display (emulated from the module
    // images just written), beside the ray-traced pinhole views from the same eyes.
    const ModuleImages images = LoadModuleImages(dir / "modules", d);
    const Emulator emulator(d);
    const RayTracer tracer(scene, DisplayFromWorld(scene, d));
    nlohmann::json eyes = nlohmann::json::array();
    std::printf("\n%-24s %10s %8s\n", "eye (mm)", "PSNR (dB)", "SSIM");
    int k = 0;
    for (const Eigen::Vector3d& eye : ObserverLineEyes(d, 5)) {
      const cv::Mat emulated = emulator.Render(images, eye).image;
      const cv::Mat pinhole = RenderView(tracer, d, eye, emulator.width(), emulator.height()).colour;
      const ImageMetrics m = CompareImages(pinhole, emulated);
      cv::Mat both;
      cv::hconcat(pinhole, emulated, both);
      WritePng(dir / "eyes" / fmt::format("eye_{}_pinhole_vs_emulated.png", k++), both);
      eyes.push_back({{"eye_mm", {eye.x(), eye.y(), eye.z()}}, {"psnr", m.psnr_db}, {"ssim", m.ssim}, {"rmse", m.rmse}});
      std::printf("%-24s %10.2f %8.4f\n", fmt::format("({:.0f}, {:.0f}, {:.0f})", eye.x(), eye.y(), eye.z()).c_str(),
                  m.psnr_db, m.ssim);
    }
    summary["emulated_vs_pinhole"] = eyes;
    std::vector<cv::Mat> frames;
    for (const Eigen::Vector3d& eye : ObserverLineEyes(d, 50)) frames.push_back(emulator.Render(images, eye).image);
    WriteMp4(dir / "parallax.mp4", frames, 25.0);
    WriteJsonFile(dir / "summary.json", summary);
    std::printf("\ncapture: %zu cameras of %s in %.2f s -> %s/capture\n", rig.cameras.size(), rig.name.c_str(),
                capture_s, dir.c_str());
    std::printf("module images: %d modules (%.1f M rays) in %.2f s with file writes -> %s/modules\n",
                d.num_modules(), rays / 1e6, modules_s, dir.c_str());
    std::printf("wrote %s: display.txt, display.json, display_geometry.png, view_centre.png, eyes/ (pinhole | "
                "emulated), parallax.mp4, summary.json\n",
                dir.c_str());
  });
}

}  // namespace lfd::cli
