// lfd display patterns | simulate-photos | calibrate (docs/calibration.md)
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "lfd/calibrate/calibration_patterns.h"
#include "lfd/calibrate/display_calibration.h"
#include "lfd/calibrate/photo_simulation.h"
#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/display/display_perturbation.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/log.h"
#include "lfd/util/progress.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {

std::string PhotoName(int module, const char* pattern) { return fmt::format("module_{:03d}_{}.png", module, pattern); }

// The photographs a calibration expects of `design`: each module's checkerboard and mirror pattern.
PhotoManifest ManifestFor(const std::string& design_name, const Display& design, const PatternOptions& patterns) {
  PhotoManifest m;
  m.design = design_name;
  m.camera = "camera.json";
  for (int i = 0; i < design.num_modules(); ++i) {
    const CheckerboardLayout board = CheckerboardFor(design, i, patterns);
    if (board.squares_x >= patterns.min_squares && board.squares_y >= patterns.min_squares) {
      m.photos.push_back({i, "checkerboard", PhotoName(i, "checkerboard"), board});
    }
    m.photos.push_back({i, "mirror", PhotoName(i, "mirror"), {}});
  }
  return m;
}

Camera LoadCalibrationCamera(const std::filesystem::path& file) {
  const Rig rig = LoadRigFile(file);
  LFD_REQUIRE(!rig.cameras.empty(), "{}: no camera", file.string());
  LFD_REQUIRE(rig.unit == "mm", "{}: unit \"{}\"; the calibration camera's world is the display frame in mm (\"unit\": \"mm\")", file.string(),
              rig.unit);
  return rig.cameras[0];
}

void WriteCamera(const Camera& camera, const std::filesystem::path& file) {
  Rig rig;
  rig.name = "calibration camera";
  rig.unit = "mm";
  rig.cameras = {camera};
  WriteRigFile(rig, file);
}

}  // namespace

void AddDisplayCalibrationCommands(CLI::App& display) {
  struct PatternArgs {
    std::string display, out;
    PatternOptions patterns;
  };
  auto pa = std::make_shared<PatternArgs>();
  CLI::App* patterns = display.add_subcommand(
      "patterns", "Write the calibration patterns as module images: DIR/checkerboard/ and DIR/mirror/ (module_NNN.png), and DIR/photos.json, "
                  "the photographs a calibration expects");
  patterns->add_option("display", pa->display, "The design: preset name or display JSON file")->required();
  patterns->add_option("--out", pa->out, "Output folder")->required();
  patterns->add_option("--square-px", pa->patterns.square_px, "Checkerboard square (module pixels)")->capture_default_str();
  patterns->add_option("--margin-px", pa->patterns.margin_px, "Kept clear at the viewport's edges and the mirror boundary")->capture_default_str();
  patterns->callback([pa] {
    pa->patterns.Check();
    const Display design = LoadDisplay(pa->display);
    const PhotoManifest manifest = ManifestFor(pa->display, design, pa->patterns);
    StagingFolder staging(pa->out, output_kind::kCalibrationPatterns);
    std::filesystem::create_directories(staging.path() / "checkerboard");
    std::filesystem::create_directories(staging.path() / "mirror");
    for (const CalibrationPhoto& p : manifest.photos) {
      const ModuleProjection& m = design.module(p.module);
      const cv::Mat image = p.pattern == "mirror" ? MirrorPatternImage(m.width(), m.height()) : CheckerboardImage(p.board, m.width(), m.height());
      WritePng(staging.path() / p.pattern / fmt::format("module_{:03d}.png", p.module), image);
    }
    WriteJsonFile(staging.path() / "photos.json", manifest.ToJson());
    staging.Commit();
    std::printf("%s: patterns for %d modules of %s (photograph them into the names photos.json lists)\n", pa->out.c_str(),
                design.num_modules(), design.name().c_str());
  });

  struct SimulateArgs {
    std::string truth, design = "lfd72", camera, out, modules;
    PatternOptions patterns;
    PhotoOptions photo;
  };
  auto sa = std::make_shared<SimulateArgs>();
  CLI::App* simulate = display.add_subcommand(
      "simulate-photos", "Photographs of the diffuser-covered screen while each module of a true display shows each pattern (docs/calibration.md)");
  simulate->add_option("--display", sa->truth, "The true display (lfd display perturb writes one)")->required();
  simulate->add_option("--design", sa->design, "The design the patterns are made for")->capture_default_str();
  simulate->add_option("--camera", sa->camera, "The camera: a rig JSON, unit mm, world = display frame (default: 1920×1080 at the observer, k1 = −0.05)");
  simulate->add_option("--out", sa->out, "Output folder: photos.json, camera.json and the photographs")->required();
  simulate->add_option("--modules", sa->modules, "Only modules FIRST:LAST");
  simulate->add_option("--seed", sa->photo.seed, "Sensor noise seed")->capture_default_str();
  simulate->add_option("--blur-px", sa->photo.blur_px, "σ of the camera blur (camera pixels)")->capture_default_str();
  simulate->add_option("--noise", sa->photo.noise, "σ of the sensor noise (levels)")->capture_default_str();
  simulate->add_option("--vignetting", sa->photo.vignetting, "Weight of the cos⁴ fall-off")->capture_default_str();
  simulate->callback([sa] {
    sa->photo.Check();
    const Display truth = LoadDisplay(sa->truth), design = LoadDisplay(sa->design);
    LFD_REQUIRE(truth.num_modules() == design.num_modules(), "simulate-photos: {} has {} modules, the design {} has {}", sa->truth,
                truth.num_modules(), sa->design, design.num_modules());
    const Camera camera = sa->camera.empty() ? DefaultCalibrationCamera(design) : LoadCalibrationCamera(sa->camera);
    int first = 0, last = design.num_modules();
    if (!sa->modules.empty()) std::tie(first, last) = ParseRange("--modules", sa->modules);
    LFD_REQUIRE(first >= 0 && last <= design.num_modules() && first < last, "--modules {}:{}: expected a range within 0:{}", first, last,
                design.num_modules());
    PhotoManifest manifest = ManifestFor(sa->design, design, sa->patterns);
    std::erase_if(manifest.photos, [&](const CalibrationPhoto& p) { return p.module < first || p.module >= last; });
    StagingFolder staging(sa->out, output_kind::kCalibrationPhotos);
    ScopedTimer timer("simulate-photos");
    ProgressReporter progress("photographs", static_cast<int64_t>(manifest.photos.size()));
    for (const CalibrationPhoto& p : manifest.photos) {
      const ModuleProjection& m = design.module(p.module);
      const cv::Mat pattern = p.pattern == "mirror" ? MirrorPatternImage(m.width(), m.height()) : CheckerboardImage(p.board, m.width(), m.height());
      WritePng(staging.path() / p.file, SimulatePhoto(truth, camera, p.module, pattern, sa->photo));
      progress.Advance();
    }
    progress.Done();
    WriteCamera(camera, staging.path() / "camera.json");
    WriteJsonFile(staging.path() / "photos.json", manifest.ToJson());
    staging.Commit();
    std::printf("%s: %zu photographs of modules %d…%d of %s\n", sa->out.c_str(), manifest.photos.size(), first, last - 1, truth.name().c_str());
  });

  struct CalibrateArgs {
    std::string photos, design, out, truth;
    CalibrationOptions options;
    bool json = false;
  };
  auto ca = std::make_shared<CalibrateArgs>();
  CLI::App* calibrate = display.add_subcommand("calibrate", "A calibrated display JSON from photographs of the patterns (docs/calibration.md)");
  calibrate->add_option("--photos", ca->photos, "The photographs' folder (photos.json)")->required();
  calibrate->add_option("--design", ca->design, "The design (default: the one photos.json names)");
  calibrate->add_option("--out", ca->out, "The calibrated display's JSON")->required();
  calibrate->add_option("--truth", ca->truth, "A true display to measure the result against (simulations): screen hit points, module pixels RMS");
  calibrate->add_option("--outlier-px", ca->options.outlier_px, "Corners this far from the fit are dropped")->capture_default_str();
  calibrate->add_flag("--json", ca->json, "Print JSON (modules calibrated, fallbacks and why, residuals, mirrors; with --truth the hit-point errors)");
  calibrate->callback([ca] {
    RequireExtension("--out", ca->out, ".json");
    const std::filesystem::path folder(ca->photos);
    const PhotoManifest manifest = PhotoManifest::FromJson(JsonValue::Load(folder / "photos.json"));
    const std::string design_name = ca->design.empty() ? manifest.design : ca->design;
    const Display design = LoadDisplay(design_name);
    const Camera camera = LoadCalibrationCamera(folder / manifest.camera);
    Timer timer;
    const DisplayCalibrationResult result = CalibrateDisplay(design, camera, manifest, folder, ca->options);
    const double seconds = timer.ElapsedSeconds();
    const nlohmann::json display_json = result.DisplayJson(LoadDisplayJson(design_name), design);
    const Display calibrated = DisplayFromJson(JsonValue::Parse(display_json.dump(), ca->out));  // checked before it is written
    WriteJsonFile(ca->out, display_json);
    int ok = 0;
    double residual = 0;
    for (const ModuleCalibration& c : result.modules) {
      if (!c.calibrated) {
        spdlog::warn("{} (the design's projection kept)", c.why);
        continue;
      }
      ++ok;
      residual += c.rms_px * c.rms_px;
    }
    nlohmann::json summary = {{"out", ca->out}, {"calibrated", ok}, {"modules", design.num_modules()},
                              {"fallback_modules", display_json["calibration"]["fallback_modules"]},
                              {"corner_rms_px", ok ? std::sqrt(residual / ok) : 0.0}, {"seconds", seconds},
                              {"per_module", display_json["calibration"]["modules"]}};
    std::string against;
    if (!ca->truth.empty()) {
      const Display truth = LoadDisplay(ca->truth);
      const HitPointError calibrated_error = ScreenHitPointError(truth, calibrated), design_error = ScreenHitPointError(truth, design);
      int agree = 0;
      nlohmann::json disagree = nlohmann::json::array();
      for (const ModuleCalibration& c : result.modules) {
        const auto [left, right] = MirroredSides(truth, c.module);
        if (left == c.mirrored_left && right == c.mirrored_right) ++agree;
        else disagree.push_back({{"module", c.module}, {"true", {left, right}}, {"found", {c.mirrored_left, c.mirrored_right}}});
      }
      summary["mirrors"] = {{"agree", agree}, {"disagree", disagree}};
      summary["hit_points"] = {{"calibrated_rms_px", calibrated_error.rms_px_all}, {"calibrated_worst_module", calibrated_error.worst_module},
                               {"calibrated_worst_module_rms_px", calibrated_error.worst_module_rms_px},
                               {"design_rms_px", design_error.rms_px_all}, {"design_worst_module_rms_px", design_error.worst_module_rms_px}};
      against = fmt::format("; against {}: screen hit points {:.3f} module pixels RMS (worst module {}: {:.3f}), the design {:.2f} (worst {:.2f}); "
                            "mirrored viewports as the truth has them for {} of {} modules",
                            ca->truth, calibrated_error.rms_px_all, calibrated_error.worst_module, calibrated_error.worst_module_rms_px,
                            design_error.rms_px_all, design_error.worst_module_rms_px, agree, design.num_modules());
    }
    if (ca->json) {
      std::printf("%s\n", summary.dump(2).c_str());
      return;
    }
    std::printf("%s: %d of %d modules calibrated in %.1f s, corners fitted to %.3f module pixels RMS%s\n", ca->out.c_str(), ok,
                design.num_modules(), seconds, summary["corner_rms_px"].get<double>(), against.c_str());
  });
}

}  // namespace lfd::cli
