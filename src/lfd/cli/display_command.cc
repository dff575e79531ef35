// lfd display list | info | plot | perturb
#include <cstdio>
#include <memory>

#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/display/display_perturbation.h"
#include "lfd/display/display_plot.h"
#include "lfd/display/display_summary.h"
#include "lfd/util/log.h"
#include "lfd/util/timer.h"

namespace lfd::cli {

void AddDisplayCommands(CLI::App& app) {
  CLI::App* display = app.add_subcommand("display", "Light field display models");
  display->require_subcommand(1);

  display->add_subcommand("list", "List the display presets")->callback([] {
    for (const auto& name : DisplayPresetNames()) {
      const Display d = LoadDisplayPreset(name);
      std::printf("%-10s %s\n", name.c_str(), d.description().c_str());
    }
  });

  struct InfoArgs {
    std::string display;
    bool json = false;
  };
  auto info_args = std::make_shared<InfoArgs>();
  CLI::App* info = display->add_subcommand("info", "Print a display's figures");
  info->add_option("display", info_args->display, "Preset name or display JSON file")->required();
  info->add_flag("--json", info_args->json, "Print one JSON object instead of text");
  info->callback([info_args] {
    const Display d = LoadDisplay(info_args->display);
    if (info_args->json) {
      std::printf("%s\n", DisplaySummaryJson(d).dump(2).c_str());
    } else {
      std::printf("%s", DisplaySummaryText(d).c_str());
    }
  });

  struct PlotArgs {
    std::string display, out;
    DisplayPlotOptions options;
  };
  auto plot_args = std::make_shared<PlotArgs>();
  CLI::App* plot = display->add_subcommand(
      "plot", "Draw a top-down (x-z) picture of screen, modules, mirrors, observer line and rays");
  plot->add_option("display", plot_args->display, "Preset name or display JSON file")->required();
  plot->add_option("--out", plot_args->out, "Output PNG file")->required();
  plot->add_option("--width", plot_args->options.width_px, "Image width in pixels")
      ->capture_default_str();
  plot->add_option("--fans", plot_args->options.modules_with_rays, "Modules whose rays are drawn")
      ->capture_default_str();
  plot->add_option("--rays", plot_args->options.rays_per_module, "Rays per module")
      ->capture_default_str();
  plot->callback([plot_args] {
    RequireExtension("--out", plot_args->out, ".png");
    plot_args->options.Check();
    ScopedTimer timer("display plot");
    const Display d = LoadDisplay(plot_args->display);
    WriteDisplayPlot(d, plot_args->out, plot_args->options);
    spdlog::info("wrote {}", plot_args->out);
  });

  struct PerturbArgs {
    std::string display, out;
    PerturbationOptions options;
    bool json = false;
  };
  auto perturb_args = std::make_shared<PerturbArgs>();
  CLI::App* perturb = display->add_subcommand(
      "perturb", "Write a \"true\" display to calibrate against: the design's modules moved, turned, zoomed and distorted (docs/calibration.md)");
  perturb->add_option("display", perturb_args->display, "Preset name or display JSON file (the design)")->required();
  perturb->add_option("--out", perturb_args->out, "The true display's JSON")->required();
  perturb->add_option("--seed", perturb_args->options.seed, "Random seed")->capture_default_str();
  perturb->add_option("--position-mm", perturb_args->options.position_mm, "σ of each module centre coordinate (mm)")->capture_default_str();
  perturb->add_option("--rotation-deg", perturb_args->options.rotation_deg, "σ of each module's turn (degrees)")->capture_default_str();
  perturb->add_option("--focal-percent", perturb_args->options.focal_percent, "σ of each focal length (%)")->capture_default_str();
  perturb->add_option("--principal-px", perturb_args->options.principal_px, "σ of each principal point coordinate (pixels)")
      ->capture_default_str();
  perturb->add_option("--distortion-px", perturb_args->options.distortion_px, "Radial lens distortion at the corners, at most (pixels)")
      ->capture_default_str();
  perturb->add_flag("--json", perturb_args->json, "Print how far the design is from it as JSON (rms_px, worst_module, worst_module_rms_px, per-module rms_px)");
  perturb->callback([perturb_args] {
    RequireExtension("--out", perturb_args->out, ".json");
    const PerturbArgs& a = *perturb_args;
    a.options.Check();
    const Display design = LoadDisplay(a.display);
    const nlohmann::json truth_json = PerturbedDisplayJson(LoadDisplayJson(a.display), design, a.options);
    const Display truth = DisplayFromJson(JsonValue::Parse(truth_json.dump(), a.out));  // checked before it is written
    WriteJsonFile(a.out, truth_json);
    const HitPointError e = ScreenHitPointError(truth, design);
    if (a.json) {
      std::printf("%s\n", nlohmann::json({{"out", a.out}, {"seed", a.options.seed}, {"rms_px", e.rms_px_all}, {"worst_module", e.worst_module},
                                          {"worst_module_rms_px", e.worst_module_rms_px}, {"module_rms_px", e.rms_px}})
                               .dump(2)
                               .c_str());
    } else {
      std::printf("%s: %s with %d modules perturbed (seed %u); the design misses its screen hit points by %.2f module pixels RMS "
                  "(worst module %d: %.2f px)\n",
                  a.out.c_str(), design.name().c_str(), truth.num_modules(), a.options.seed, e.rms_px_all, e.worst_module,
                  e.worst_module_rms_px);
    }
  });
  AddDisplayCalibrationCommands(*display);
}

}  // namespace lfd::cli
