// lfd retarget analyze: the retargeting function of a scene or a capture (docs/retargeting.md).
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "lfd/cli/commands.h"
#include "lfd/cli/retarget_setup.h"
#include "lfd/display/display_json.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/retarget/capture_retarget.h"
#include "lfd/retarget/retarget_plots.h"
#include "lfd/scene/scene_json.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/log.h"

namespace lfd::cli {
namespace {

struct AnalyzeArgs {
  std::string display, capture, scene, mode = "adaptive", options, plots_out, out;
  int frame = 0;
  bool json = false;
};

// The capture's retargeting geometry (its region of interest, or its explicit placement and the
// depth range its cameras see); InputError naming the capture when it has neither.
CaptureRetargetGeometry CaptureGeometry(const CaptureFolder& capture, const Display& d) {
  return CaptureRetargetGeometryOf(d, capture, (capture.folder / "capture.json").string());
}

void Analyze(const AnalyzeArgs& a) {
  const Display d = LoadDisplay(a.display);
  RetargetChoice choice = ParseRetargetChoice(a.mode, a.options);
  LFD_REQUIRE(!choice.given && choice.mode != RetargetMode::kNone,
              "--mode {}: expected fill, linear, log or adaptive", a.mode);
  // Saliency is measured whatever the mode, for the clusters' listing and the plots.
  RetargetRanges ranges;
  DepthSaliency saliency;
  if (!a.scene.empty()) {
    const Scene scene = LoadScene(a.scene);
    ranges = SceneRetargetRanges(scene, d);
    saliency = SceneSaliency(scene, d, ranges, choice.options.saliency, a.frame);
  } else {
    const CaptureFolder capture = OpenCapture(a.capture);
    LFD_REQUIRE(a.frame >= 0 && a.frame < capture.frames, "--frame {}: the capture has {} frames", a.frame,
                capture.frames);
    const CaptureRetargetGeometry g = CaptureGeometry(capture, d);
    ranges = g.ranges;
    const std::vector<cv::Mat> cameras = ReadCaptureFrame(capture, a.frame);
    saliency = MeasureSaliency(CaptureSaliencyViews(g, cameras, DepthSweepOptions()), ranges.scene_far,
                               ranges.scene_near, d.observer().z(), choice.options.saliency);
  }
  const RetargetResult result = MakeRetarget(choice.mode, d, ranges, saliency, choice.options);
  RetargetResult listed = result;
  listed.saliency = saliency;
  const nlohmann::json j = RetargetAnalysisJson(choice.mode, ranges, listed, choice.options.saliency.clusters);
  if (!a.out.empty()) WriteJsonFile(a.out, j);
  if (!a.plots_out.empty()) {
    StagingFolder staging(a.plots_out, output_kind::kRetargetPlots);
    std::vector<NamedRetarget> curves;
    for (RetargetMode m : {RetargetMode::kLinear, RetargetMode::kLog, RetargetMode::kAdaptive}) {
      curves.push_back({RetargetModeName(m), MakeRetarget(m, d, ranges, saliency, choice.options).retarget});
    }
    WritePng(staging.path() / "curves.png", PlotRetargetCurves(ranges, curves, &saliency));
    WritePng(staging.path() / "histograms.png", PlotDepthHistograms(ranges, saliency, curves));
    staging.Commit();
  }
  if (a.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s retargeting on %s: scene %.0f … %.0f mm (placed) into %.0f … %.0f mm\n", RetargetModeName(choice.mode),
              d.name().c_str(), ranges.scene_far, ranges.scene_near, ranges.display_far, ranges.display_near);
  std::printf("%-22s %-22s %s\n", "scene (mm)", "display (mm)", "saliency");
  for (const auto& c : j["clusters"]) {
    std::printf("%7.0f … %-10.0f %7.0f … %-10.0f %.4f\n", c["scene_from"].get<double>(), c["scene_to"].get<double>(),
                c["display_from"].get<double>(), c["display_to"].get<double>(), c["saliency"].get<double>());
  }
}

}  // namespace

void AddRetargetCommands(CLI::App& app) {
  CLI::App* retarget = app.add_subcommand("retarget", "Depth retargeting: fit a deep scene into the display's depth");
  retarget->require_subcommand(1);
  auto a = std::make_shared<AnalyzeArgs>();
  CLI::App* analyze = retarget->add_subcommand(
      "analyze", "The retargeting function of a scene or capture: saliency clusters and where they go");
  analyze->add_option("--display", a->display, "Display preset or JSON file")->required();
  auto* capture = analyze->add_option("--capture", a->capture, "Capture folder (depth from all-in-focus sweeps)");
  auto* scene = analyze->add_option("--scene", a->scene, "Scene (depth from the ray tracer)");
  capture->excludes(scene);
  scene->excludes(capture);
  analyze->add_option("--mode", a->mode, "fill, linear, log or adaptive")->capture_default_str();
  analyze->add_option("--options", a->options, "Retargeting options (JSON)");
  analyze->add_option("--frame", a->frame, "Frame")->check(CLI::NonNegativeNumber)->capture_default_str();
  analyze->add_flag("--json", a->json, "Print the analysis as JSON");
  analyze->add_option("--out", a->out, "Also write the analysis JSON here (usable as --retarget FILE.json)");
  analyze->add_option("--plots-out", a->plots_out, "Folder for curves.png and histograms.png");
  analyze->callback([a] {
    if (a->capture.empty() == a->scene.empty()) throw UsageError("retarget analyze: give --capture or --scene");
    if (!a->out.empty()) RequireExtension("--out", a->out, ".json");
    Analyze(*a);
  });
}

}  // namespace lfd::cli
