// lfd demo: the main job on the built-in default. Today: the 72-inch display's summary and
// geometry plot; later issues grow it into the whole pipeline.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/display/display_plot.h"
#include "lfd/display/display_summary.h"
#include "lfd/util/file_io.h"
#include "lfd/util/json.h"
#include "lfd/util/log.h"

namespace lfd::cli {

void AddDemoCommand(CLI::App& app) {
  auto out = std::make_shared<std::string>("out/demo");
  auto display_name = std::make_shared<std::string>("lfd72");
  CLI::App* demo = app.add_subcommand("demo", "Run the main job on the built-in default display");
  demo->add_option("--out", *out, "Output folder")->capture_default_str();
  demo->add_option("--display", *display_name, "Preset name or display JSON file")
      ->capture_default_str();
  demo->callback([out, display_name] {
    const Display d = LoadDisplay(*display_name);
    const std::filesystem::path dir(*out);
    std::printf("%s", DisplaySummaryText(d).c_str());
    WriteJsonFile(dir / "display.json", DisplaySummaryJson(d));
    WriteFileAtomic(dir / "display.txt", DisplaySummaryText(d));
    WriteDisplayPlot(d, dir / "display_geometry.png");
    std::printf("\nwrote %s/display.txt, display.json and display_geometry.png\n", dir.c_str());
  });
}

}  // namespace lfd::cli
