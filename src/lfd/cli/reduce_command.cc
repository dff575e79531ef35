// lfd reduce analyze | fov-study, and the `reduce` group: display-aware data reduction
// (thesis 3.5–3.6). encode: reduce_encode_command.cc; pack, unpack: reduce_pack_command.cc.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/cli/reduce_commands.h"
#include "lfd/display/display_json.h"
#include "lfd/transmit/capture_coding.h"
#include "lfd/transmit/usage_masks.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_grid.h"
#include "lfd/util/image_io.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {

void WriteMasks(const UsageAnalysis& a, const Rig& rig, const std::filesystem::path& out, bool per_node) {
  StagingFolder staging(out, output_kind::kUsageMasks);
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    WritePng(staging.path() / (rig.cameras[i].name + ".png"), a.display.masks[i]);
  }
  if (per_node) {
    for (size_t n = 0; n < a.per_node.size(); ++n) {
      for (size_t i = 0; i < rig.cameras.size(); ++i) {
        WritePng(staging.path() / fmt::format("node_{:02d}", n) / (rig.cameras[i].name + ".png"), a.per_node[n].masks[i]);
      }
    }
  }
  staging.Commit();
}

struct AnalyzeOptions {
  std::string display, rig;
  std::string masks_folder;  // --masks-out: a PNG per camera (and per node with per_node)
  bool per_node = false;
  bool json = false;
};

void RunAnalyze(const AnalyzeOptions& o) {
  ScopedTimer timer("reduce analyze");
  const Display d = LoadDisplay(o.display);
  const Rig rig = LoadRig(o.rig);
  if (!o.masks_folder.empty()) RequireReplaceableOutputFolder(o.masks_folder, output_kind::kUsageMasks);
  const UsageAnalysis analysis = AnalyzeUsage({&d, &rig, RigMatchedDisplayFromWorld(rig, d)});
  nlohmann::json j = UsageJson(analysis, d, rig);
  if (!o.per_node) j.erase("per_node");
  if (!o.masks_folder.empty()) WriteMasks(analysis, rig, o.masks_folder, o.per_node);
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("display %s, rig %s (%zu cameras)\n", d.name().c_str(), rig.name.c_str(), rig.cameras.size());
  std::printf("  views used            %d\n", analysis.display.ViewsUsed());
  std::printf("  camera pixels used    %.1f%% (%.1f%% can be dropped before transmission)\n",
              100 * analysis.display.UsedFraction(), 100 * (1 - analysis.display.UsedFraction()));
  std::printf("  per node (mean)       %.1f views, %.1f%% of pixels\n", j["mean_views_per_node"].get<double>(),
              100 * j["mean_used_fraction_per_node"].get<double>());
  if (o.per_node) {
    for (const auto& n : j["per_node"]) {
      std::printf("  node %2d modules %d:%d  %d views, %.1f%%\n", n["node"].get<int>(), n["modules"][0].get<int>(),
                  n["modules"][1].get<int>(), n["views_used"].get<int>(), 100 * n["used_fraction"].get<double>());
    }
  }
}

struct FovStudyOptions {
  std::string rig = "arc180";
  std::string picture;  // PNG of masks for fov27, fov59, fov89
  bool json = false;
};

void RunFovStudy(const FovStudyOptions& o) {
  ScopedTimer timer("reduce fov-study");
  const Rig rig = LoadRig(o.rig);
  const int thesis[] = {42, 44, 46, 48, 50, 52, 54};
  const char* names[] = {"fov27", "fov38", "fov48", "fov59", "fov69", "fov79", "fov89"};
  nlohmann::json rows = nlohmann::json::array();
  std::vector<cv::Mat> central, side;
  if (!o.json) std::printf("%-8s %10s %12s %16s %18s\n", "display", "FOV (deg)", "views used", "thesis (T. 3.1)", "mean views/node");
  for (int i = 0; i < 7; ++i) {
    const Display d = LoadDisplayPreset(names[i]);
    const UsageAnalysis a = AnalyzeUsage({&d, &rig, RigMatchedDisplayFromWorld(rig, d)});
    const nlohmann::json j = UsageJson(a, d, rig);
    rows.push_back({{"display", names[i]},
                    {"fov_deg", d.fov_deg()},
                    {"views_used", a.display.ViewsUsed()},
                    {"thesis_views_used", thesis[i]},
                    {"mean_views_per_node", j["mean_views_per_node"]},
                    {"used_fraction", a.display.UsedFraction()},
                    {"mean_used_fraction_per_node", j["mean_used_fraction_per_node"]}});
    if (!o.json) {
      std::printf("%-8s %10.1f %12d %16d %18.1f\n", names[i], d.fov_deg(), a.display.ViewsUsed(), thesis[i],
                  j["mean_views_per_node"].get<double>());
      std::fflush(stdout);
    }
    if (i == 0 || i == 3 || i == 6) {
      central.push_back(a.display.masks[rig.cameras.size() / 2]);
      side.push_back(a.display.masks[std::min(rig.cameras.size() - 1, rig.cameras.size() / 2 + 20)]);
    }
  }
  if (!o.picture.empty()) {
    std::vector<cv::Mat> masks = central;
    masks.insert(masks.end(), side.begin(), side.end());
    WritePng(o.picture, ImageGrid(masks, static_cast<int>(central.size())));
  }
  if (o.json) std::printf("%s\n", nlohmann::json({{"rig", rig.name}, {"rows", rows}}).dump(2).c_str());
}

}  // namespace

Sim3d CapturePlacement(const Display& display, const CaptureFolder& capture, bool rig_matched) {
  return rig_matched ? RigMatchedDisplayFromWorld(capture.rig, display) : CaptureDisplayFromWorld(capture, display);
}

PackMode ParsePackMode(const std::string& mode) { return mode == "mask" ? PackMode::kMask : PackMode::kBoundingBox; }

void AddReduceAnalyzeCommand(CLI::App& reduce) {
  auto o = std::make_shared<AnalyzeOptions>();
  CLI::App* analyze = reduce.add_subcommand("analyze", "Which camera pixels the display reads: usage masks");
  analyze->add_option("--display", o->display, "Display preset or JSON file")->required();
  analyze->add_option("--rig", o->rig, "Rig preset, rig JSON file, or capture folder's rig.json")->required();
  analyze->add_flag("--per-node", o->per_node, "Also report (and write masks for) every render node");
  analyze->add_flag("--json", o->json, "Print one JSON object");
  analyze->add_option("--masks-out", o->masks_folder, "Write the masks (PNG per camera) to this folder");
  analyze->callback([o] { RunAnalyze(*o); });
}

void AddReduceFovStudyCommand(CLI::App& reduce) {
  auto o = std::make_shared<FovStudyOptions>();
  CLI::App* study = reduce.add_subcommand(
      "fov-study", "Thesis Table 3.1: views used by displays of 27°…89° FOV (fov27…fov89) from one rig");
  study->add_option("--rig", o->rig, "Rig (default arc180: 180 cameras 1° apart)")->capture_default_str();
  study->add_flag("--json", o->json, "Print one JSON object");
  study->add_option("--picture", o->picture,
                    "Write masks for fov27, fov59, fov89 side by side (PNG): the central camera (top) and the "
                    "camera 20 cameras to its right (bottom)");
  study->callback([o] { RunFovStudy(*o); });
}

void AddReduceCommands(CLI::App& app) {
  CLI::App* reduce = app.add_subcommand("reduce", "Display-aware data reduction");
  reduce->require_subcommand(1);
  AddReduceAnalyzeCommand(*reduce);
  AddReduceEncodeCommand(*reduce);
  AddReducePackCommand(*reduce);
  AddReduceUnpackCommand(*reduce);
  AddReduceFovStudyCommand(*reduce);
  AddReduceRdStudyCommand(*reduce);
}

}  // namespace lfd::cli
