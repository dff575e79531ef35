// lfd demo: the main job on the built-in default. Today: the 72-inch display's summary and
// geometry plot, the ray-traced linear18 capture of the default scene, the display's module
// images and a pinhole view from the central observer; later issues grow it into the whole
// pipeline (conversion, emulation, retargeting, transmission).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/display/display_plot.h"
#include "lfd/display/display_summary.h"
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
    WriteJsonFile(dir / "summary.json", summary);
    std::printf("\ncapture: %zu cameras of %s in %.2f s -> %s/capture\n", rig.cameras.size(), rig.name.c_str(),
                capture_s, dir.c_str());
    std::printf("module images: %d modules (%.1f M rays) in %.2f s with file writes -> %s/modules\n",
                d.num_modules(), rays / 1e6, modules_s, dir.c_str());
    std::printf("wrote %s: display.txt, display.json, display_geometry.png, view_centre.png, summary.json\n",
                dir.c_str());
  });
}

}  // namespace lfd::cli
