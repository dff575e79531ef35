// lfd display list | info | plot
#include <cstdio>
#include <memory>

#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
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
}

}  // namespace lfd::cli
