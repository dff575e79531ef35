// lfd rig list | info | import | export
#include <cstdio>
#include <memory>

#include "lfd/capture/calibration_import.h"
#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/util/log.h"

namespace lfd::cli {

void AddRigCommands(CLI::App& app) {
  CLI::App* rig = app.add_subcommand("rig", "Camera rigs");
  rig->require_subcommand(1);

  rig->add_subcommand("list", "List the rig presets")->callback([] {
    for (const auto& name : RigPresetNames()) {
      const Rig r = LoadRigPreset(name);
      std::printf("%-10s %zu cameras of %dx%d\n", name.c_str(), r.cameras.size(),
                  r.cameras[0].width, r.cameras[0].height);
    }
  });

  struct InfoArgs {
    std::string rig;
    bool json = false;
  };
  auto info_args = std::make_shared<InfoArgs>();
  CLI::App* info = rig->add_subcommand("info", "Print a rig's figures");
  info->add_option("rig", info_args->rig, "Preset name or rig JSON file")->required();
  info->add_flag("--json", info_args->json, "Print one JSON object instead of text");
  info->callback([info_args] {
    const Rig r = LoadRig(info_args->rig);
    if (info_args->json) {
      std::printf("%s\n", RigSummaryJson(r).dump(2).c_str());
    } else {
      std::printf("%s", RigSummaryText(r).c_str());
    }
  });

  struct ImportArgs {
    std::vector<std::string> opencv;
    std::string colmap, out, name = "imported", unit = "m";
  };
  auto import_args = std::make_shared<ImportArgs>();
  CLI::App* import = rig->add_subcommand(
      "import", "Convert OpenCV FileStorage or COLMAP text calibration into a rig JSON file");
  auto* opencv = import->add_option("--opencv", import_args->opencv,
                                    "OpenCV YAML/XML/JSON calibration files (one camera each, or "
                                    "a 'cameras' sequence)");
  auto* colmap = import->add_option("--colmap", import_args->colmap,
                                    "Folder with COLMAP cameras.txt and images.txt");
  opencv->excludes(colmap);
  import->add_option("--out", import_args->out, "Output rig JSON file")->required();
  import->add_option("--name", import_args->name, "Rig name")->capture_default_str();
  import->add_option("--unit", import_args->unit, "World unit of the calibration")
      ->check(CLI::IsMember({"m", "cm", "mm"}))
      ->capture_default_str();
  import->callback([import_args] {
    RequireExtension("--out", import_args->out, ".json");
    if (import_args->opencv.empty() && import_args->colmap.empty()) {
      throw UsageError("rig import: give --opencv FILE... or --colmap DIR");
    }
    std::vector<std::filesystem::path> files(import_args->opencv.begin(), import_args->opencv.end());
    const Rig r = files.empty() ? ImportColmap(import_args->colmap, import_args->name, import_args->unit)
                                : ImportOpenCvCalibration(files, import_args->name, import_args->unit);
    WriteRigFile(r, import_args->out);
    spdlog::info("wrote {} ({} cameras)", import_args->out, r.cameras.size());
  });

  struct ExportArgs {
    std::string rig, out;
  };
  auto export_args = std::make_shared<ExportArgs>();
  CLI::App* exp = rig->add_subcommand("export", "Write a rig (e.g. a preset) as a JSON camera list");
  exp->add_option("rig", export_args->rig, "Preset name or rig JSON file")->required();
  exp->add_option("--out", export_args->out, "Output rig JSON file")->required();
  exp->callback([export_args] {
    RequireExtension("--out", export_args->out, ".json");
    WriteRigFile(LoadRig(export_args->rig), export_args->out);
    spdlog::info("wrote {}", export_args->out);
  });
}

}  // namespace lfd::cli
