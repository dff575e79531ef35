// lfd quality: how plain conversion looks against ray-traced truth as the camera count grows
// (thesis 2.7.3, Figure 2.10, eq. 2.13 N_cc = FOV / Φ).
#include <cmath>
#include <cstdio>
#include <memory>

#include <opencv2/core.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/emulate/conversion_quality.h"
#include "lfd/scene/scene_json.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_grid.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/progress.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {


nlohmann::json MetricsJson(const ImageMetrics& m) { return {{"psnr_db", m.psnr_db}, {"ssim", m.ssim}}; }

nlohmann::json RigQualityJson(const RigQuality& q) {
  nlohmann::json eyes = nlohmann::json::array();
  for (const EyeQuality& e : q.scores.eyes) {
    eyes.push_back({{"eye_mm", {e.eye.x(), e.eye.y(), e.eye.z()}},
                    {"vs_truth", MetricsJson(e.vs_truth)},
                    {"vs_pinhole", MetricsJson(e.vs_pinhole)}});
  }
  return {{"rig", q.rig},
          {"cameras", q.cameras},
          {"spacing_deg", q.spacing_deg},
          {"spacing_in_phi", q.spacing_in_phi},
          {"fov_coverage", q.fov_coverage},
          {"vs_truth", MetricsJson(q.scores.mean_vs_truth)},
          {"vs_pinhole", MetricsJson(q.scores.mean_vs_pinhole)},
          {"capture_s", q.capture_s},
          {"convert_s", q.convert_s},
          {"eyes", eyes}};
}

// The fewest cameras whose mean PSNR (against the truth, or the pinhole view) is within 1 dB
// of the best rig's.
int KneeCameras(const std::vector<RigQuality>& rigs, bool vs_pinhole) {
  auto psnr = [&](const RigQuality& q) {
    return vs_pinhole ? q.scores.mean_vs_pinhole.psnr_db : q.scores.mean_vs_truth.psnr_db;
  };
  double best = -1;
  for (const RigQuality& q : rigs) best = std::max(best, psnr(q));
  int knee = 0;
  for (const RigQuality& q : rigs) {
    if (psnr(q) >= best - 1.0 && (knee == 0 || q.cameras < knee)) knee = q.cameras;
  }
  return knee;
}

struct QualityOptions {
  std::string display = "lfd72";
  std::string out_folder;  // quality.json and every eye's views
  std::string camera_resolution = "640x480";  // of the --counts rigs
  std::string picture;     // the central eye's views, a row per scene
  std::vector<std::string> scenes = {"default", "layers"};
  std::vector<std::string> rigs = {"linear18", "linear27", "linear91", "linear180"};
  std::vector<int> counts;  // linear rigs spanning the FOV with these camera counts
  int eyes = 5;
  bool no_ssim = false, json = false;
  int pixel_samples = PixelSampling::kGroundTruthPerAxis;  // rays a pixel side in every ray-traced picture
};

// WxH of 16…4095 pixels (the conversion tables' limit); UsageError otherwise.
std::pair<int, int> ParseCameraResolution(const std::string& text) {
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w < 16 || h < 16 || w > 4095 || h > 4095) {
    throw UsageError("--camera-resolution: expected WxH of 16…4095 pixels (e.g. 640x480), got \"" + text + "\"");
  }
  return {w, h};
}

void RunQuality(const QualityOptions& o) {
  if (!o.picture.empty() && !o.picture.ends_with(".png") && !o.picture.ends_with(".jpg") &&
      !o.picture.ends_with(".jpeg")) {
    throw UsageError("--picture: expected a .png, .jpg or .jpeg file name, got \"" + o.picture + "\"");
  }
  ScopedTimer timer("quality");
  const Display d = LoadDisplay(o.display);
  const auto [cam_w, cam_h] = ParseCameraResolution(o.camera_resolution);
  std::vector<Rig> rigs;
  for (const std::string& r : o.rigs) rigs.push_back(LoadRig(r));
  for (int n : o.counts) rigs.push_back(SpanningLinearRig(d, n, cam_w, cam_h));
  LFD_REQUIRE(!rigs.empty(), "quality: no rigs given (--rig or --counts)");
  ConversionQualityOptions options;
  options.eyes = o.eyes;
  options.ssim = !o.no_ssim;
  options.pixel_samples = o.pixel_samples;
  options.Check();

  std::optional<StagingFolder> staging;
  if (!o.out_folder.empty()) staging.emplace(o.out_folder, output_kind::kQualityReport);
  ProgressReporter progress("quality", static_cast<int64_t>(o.scenes.size() * (rigs.size() + 1)));
  nlohmann::json scenes = nlohmann::json::array();
  std::string text;
  std::vector<cv::Mat> picture;
  for (const std::string& scene_name : o.scenes) {
    const Scene scene = LoadScene(scene_name);
    const QualityReference reference = MakeQualityReference(scene, d, options);
    progress.Advance();
    std::vector<RigQuality> results;
    const size_t centre = reference.eyes.size() / 2;
    // The middle half of the screen, where the eyes' views differ most from one another.
    const cv::Mat& first = reference.emulated_truth[centre];
    const cv::Rect middle(first.cols / 4, first.rows / 4, first.cols / 2, first.rows / 2);
    picture.push_back(first(middle).clone());
    for (const Rig& rig : rigs) {
      RigQuality r = MeasurePlainConversion(scene, d, rig, reference, options);
      picture.push_back(r.scores.views[centre](middle).clone());
      if (staging) {
        const std::filesystem::path folder = staging->path() / scene.name;
        for (size_t e = 0; e < r.scores.views.size(); ++e) WritePng(folder / fmt::format("{}_eye{}.png", r.rig, e), r.scores.views[e]);
      }
      r.scores.views.clear();
      results.push_back(std::move(r));
      progress.Advance();
    }
    if (staging) {
      for (size_t e = 0; e < reference.eyes.size(); ++e) {
        WritePng(staging->path() / scene.name / fmt::format("truth_eye{}.png", e), reference.emulated_truth[e]);
        WritePng(staging->path() / scene.name / fmt::format("pinhole_eye{}.png", e), reference.pinhole[e]);
      }
    }
    nlohmann::json rows = nlohmann::json::array();
    text += fmt::format("\nscene {} on {}: {} eyes on the observer line; truth = emulated ray-traced module images\n",
                        scene.name, d.name(), reference.eyes.size());
    text += fmt::format("{:<12} {:>7} {:>9} {:>9} {:>14} {:>10} {:>16} {:>12} {:>9}\n", "rig", "cameras",
                        "spacing°", "spacing/Φ", "PSNR vs truth", "SSIM", "PSNR vs pinhole", "SSIM", "convert s");
    for (const RigQuality& r : results) {
      rows.push_back(RigQualityJson(r));
      text += fmt::format("{:<12} {:>7} {:>9.3f} {:>9.2f} {:>14.2f} {:>10.4f} {:>16.2f} {:>12.4f} {:>9.2f}\n", r.rig,
                          r.cameras, r.spacing_deg, r.spacing_in_phi, r.scores.mean_vs_truth.psnr_db,
                          r.scores.mean_vs_truth.ssim, r.scores.mean_vs_pinhole.psnr_db, r.scores.mean_vs_pinhole.ssim, r.convert_s);
    }
    const int knee_truth = KneeCameras(results, false), knee_pinhole = KneeCameras(results, true);
    text += fmt::format(
        "knee (fewest cameras within 1 dB of the best rig): {} against the truth, {} against the pinhole view "
        "(N_cc = FOV/Φ = {:.1f})\n",
        knee_truth, knee_pinhole, CamerasNeeded(d));
    scenes.push_back({{"scene", scene.name},
                      {"knee_cameras_vs_truth", knee_truth},
                      {"knee_cameras_vs_pinhole", knee_pinhole},
                      {"rigs", rows}});
  }
  progress.Done();
  const nlohmann::json result = {{"display", d.name()},
                                 {"fov_deg", d.fov_deg()},
                                 {"angular_resolution_deg", d.angular_resolution_deg()},
                                 {"cameras_needed", CamerasNeeded(d)},
                                 {"eyes", o.eyes},
                                 {"scenes", scenes}};
  if (!o.picture.empty()) WritePicture(o.picture, ImageGrid(picture, static_cast<int>(rigs.size()) + 1));
  if (staging) {
    WriteJsonFile(staging->path() / "quality.json", result);
    staging->Commit();
  }
  if (o.json) {
    std::printf("%s\n", result.dump(2).c_str());
  } else {
    std::printf("display %s: FOV %.1f°, Φ %.3f°, N_cc = FOV/Φ = %.1f cameras%s", d.name().c_str(), d.fov_deg(),
                d.angular_resolution_deg(), CamerasNeeded(d), text.c_str());
  }
}

}  // namespace

void AddQualityCommand(CLI::App& app) {
  auto a = std::make_shared<QualityOptions>();
  CLI::App* q = app.add_subcommand(
      "quality", "Plain conversion against ray-traced truth for rigs of growing camera count (thesis 2.7.3)");
  q->add_option("--display", a->display, "Display preset or JSON file")->capture_default_str();
  q->add_option("--scene", a->scenes, "Scenes, comma-separated")->delimiter(',')->capture_default_str();
  q->add_option("--rig", a->rigs, "Rigs (presets or JSON files), comma-separated; stood on the observer line")
      ->delimiter(',')
      ->capture_default_str();
  q->add_option("--counts", a->counts,
                "Also linear rigs of these camera counts spanning the display's field of view, comma-separated")
      ->delimiter(',')
      ->check(CLI::Range(2, 254));
  q->add_option("--camera-resolution", a->camera_resolution, "WxH of the --counts rigs' cameras")
      ->capture_default_str();
  q->add_option("--eyes", a->eyes, "Eyes along the observer line")->check(CLI::Range(1, 100))->capture_default_str();
  q->add_flag("--no-ssim", a->no_ssim, "PSNR only (SSIM costs about 0.5 s per view)");
  AddPixelSamplesOption(q, &a->pixel_samples);
  q->add_flag("--json", a->json, "Print one JSON object");
  q->add_option("--out", a->out_folder,
                "Folder for quality.json and every eye's views (truth, pinhole, each rig's conversion)");
  q->add_option("--picture", a->picture,
                "Write the central eye's view (the middle of the screen) of the truth and of every rig, a row per "
                "scene, as one PNG or JPEG (.png, .jpg)");
  q->callback([a] { RunQuality(*a); });
}

}  // namespace lfd::cli
