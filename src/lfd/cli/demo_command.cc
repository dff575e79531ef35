// lfd demo: the main job on the built-in default. Today: the 72-inch display's summary and
// geometry plot, a ray-traced linear18 capture of the default scene with the cameras on the
// observer line, the display's ray-traced module images, a pinhole view from the central
// observer, five emulated eyes beside their pinhole views, the parallax animation, plain
// conversion of the capture scored against the ray-traced truth, all-in-focus conversion beside
// it with the depth it found, and the data-reduction figures (usage masks, used fraction, H.264
// coded size); later issues add retargeting and the cluster.
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/cli/demo_report.h"
#include "lfd/display/display_json.h"
#include "lfd/display/display_plot.h"
#include "lfd/display/display_summary.h"
#include "lfd/emulate/conversion_quality.h"
#include "lfd/emulate/emulator.h"
#include "lfd/emulate/metrics.h"
#include "lfd/emulate/module_images.h"
#include "lfd/emulate/observer_eyes.h"
#include "lfd/emulate/video_writer.h"
#include "lfd/lightfield/all_in_focus.h"
#include "lfd/cli/retarget_setup.h"
#include "lfd/cluster/live_run.h"
#include "lfd/emulate/retarget_quality.h"
#include "lfd/retarget/retarget_plots.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/image_io.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/scene_json.h"
#include "lfd/transmit/capture_coding.h"
#include "lfd/util/output_files.h"
#include "lfd/util/depth_picture.h"
#include "lfd/util/image_grid.h"
#include "lfd/util/json.h"
#include "lfd/util/log.h"
#include "lfd/util/progress.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {

std::string EyeLabel(const Eigen::Vector3d& eye) { return fmt::format("({:.0f}, {:.0f}, {:.0f})", eye.x(), eye.y(), eye.z()); }

// One line per node of a live run's report (RunCluster's "nodes"): frames rendered (and
// retargeted, where the front end retargets), lost, the node's frame rate and its latency.
void PrintLiveNodes(const nlohmann::json& nodes) {
  const auto ms = [](const nlohmann::json& v) { return v.is_null() ? 0.0 : v.get<double>(); };
  for (const auto& n : nodes) {
    const uint64_t retargeted = n.value("retargeted", uint64_t{0});
    std::printf("  node %d: rendered %llu%s, lost %llu, %.2f frames/s, latency median %.0f ms, p99 %.0f ms\n",
                n["node"].get<int>(), static_cast<unsigned long long>(n["rendered"].get<uint64_t>()),
                retargeted ? fmt::format(" (retargeted {})", retargeted).c_str() : "",
                static_cast<unsigned long long>(n["lost"].get<uint64_t>()), n.value("fps", 0.0),
                ms(n["latency"]["median_ms"]), ms(n["latency"]["p99_ms"]));
  }
}

struct DemoOptions {
  std::string out = "out/demo";
  std::string display = "lfd72";
  std::string scene = "default";
  std::string rig = "linear18";
  bool quick = false;  // a reduced run (tests): 5 frames, no retargeted module images, 10 parallax eyes
  int pixel_samples = PixelSampling::kGroundTruthPerAxis;  // rays a pixel side in every ray-traced picture
};

// One run of the demo: its steps in order, sharing what earlier steps made. The whole output
// folder is staged and committed at the end: an earlier demo's output is replaced whole, a
// folder lfd did not write is refused before any work.
struct DemoRun {
  explicit DemoRun(const DemoOptions& options)
      : o(options), output(options.out, output_kind::kDemo), dir(output.path()), shown(output.target()), d(LoadDisplay(o.display)) {}

  PixelSampling Sampling() const { return PixelSampling{o.pixel_samples}; }
  ConversionQualityOptions Quality() const {
    ConversionQualityOptions q;
    q.pixel_samples = o.pixel_samples;
    return q;
  }

  void Run() {
    DisplayAndScene();
    RenderTruth();
    EmulatedEyes();
    PlainConversion();
    AllInFocusConversion();
    Retargeting();
    DataReduction();
    LiveCluster();
    LiveAllInFocus();
    ParallaxAndSummary();
  }

  // One GOP of frames, so the coded size per frame is an I frame and its P frames (--quick: 5).
  int Frames() const { return o.quick ? 5 : 25; }

  void DisplayAndScene() {
      std::printf("%s", DisplaySummaryText(d).c_str());
      WriteJsonFile(dir / "display.json", DisplaySummaryJson(d));
      WriteFileAtomic(dir / "display.txt", DisplaySummaryText(d));
      WriteDisplayPlot(d, dir / "display_geometry.png");
      scene = LoadScene(o.scene);
      std::printf("\n%s", SceneSummaryText(scene).c_str());
      summary = {{"display", DisplaySummaryJson(d)}, {"scene", SceneSummaryJson(scene)}};
  }

  // The capture, the display's module images and the central pinhole view, all ray traced.
  void RenderTruth() {
    Timer timer;
    rig = PlaceRigOnObserverLine(LoadRig(o.rig), scene, d);
    WriteRigCapture(scene, rig, Frames(), dir / "capture", Sampling());
    capture_s = timer.ElapsedSeconds();
    summary["capture"] = {{"rig", rig.name}, {"cameras", rig.cameras.size()}, {"frames", Frames()},
                          {"placement", "cameras on the observer line"}, {"folder", "capture"}, {"seconds", capture_s}};

    timer.Restart();
    WriteDisplayRender(scene, d, 0, d.num_modules(), dir / "modules", nullptr, Sampling());
    modules_s = timer.ElapsedSeconds();
    for (int m = 0; m < d.num_modules(); ++m) rays += 1.0 * d.module(m).width() * d.module(m).height();
    rays *= o.pixel_samples * o.pixel_samples;
    summary["module_images"] = {{"modules", d.num_modules()}, {"rays", rays},
                                {"pixel_samples", o.pixel_samples * o.pixel_samples}, {"folder", "modules"},
                                {"seconds_including_file_writes", modules_s}};

    WriteEyeView(scene, d, d.observer(), d.equivalent_width(), d.equivalent_height(), dir / "view_centre.png",
                 dir / "view_centre.depth.pfm", nullptr, Sampling());
  }

  // Nine module images across the display and their ray-traced depth, for the report.
  void ModuleSheets() {
    std::vector<cv::Mat> colour, depth;
    const double range = std::max(d.comfortable_front_mm(), d.comfortable_back_mm());
    for (int k = 0; k < 9; ++k) {
      const int m = k * (d.num_modules() - 1) / 8;
      cv::Mat small;
      cv::resize(images.images[static_cast<size_t>(m)], small, cv::Size(), 0.25, 0.25, cv::INTER_AREA);
      colour.push_back(small);
      const cv::Mat z = ReadImage(dir / "modules" / fmt::format("module_{:03d}.depth.pfm", m), cv::IMREAD_UNCHANGED);
      cv::resize(DepthPicture(z, range, -range), small, cv::Size(), 0.25, 0.25, cv::INTER_NEAREST);
      depth.push_back(small);
    }
    WritePng(dir / "modules_sheet.png", ImageGrid(colour, 3));
    WritePng(dir / "depth_sheet.png", ImageGrid(depth, 3));
  }

  void EmulatedEyes() {
    // What five eyes along the observer line see on the display (emulated from the module
    // images just written), beside the ray-traced pinhole views from the same eyes.
    images = LoadModuleImages(dir / "modules", d);
    ModuleSheets();
    reference.emplace(MakeQualityReference(scene, d, Quality(), &images));
    const QualityReference& reference = *this->reference;
    nlohmann::json eyes = nlohmann::json::array();
    std::printf("\nemulated ray-traced module images against pinhole views\n%-24s %10s %8s\n", "eye (mm)", "PSNR (dB)",
                "SSIM");
    for (size_t k = 0; k < reference.eyes.size(); ++k) {
      const Eigen::Vector3d& eye = reference.eyes[k];
      // The reference already holds these images' emulated views.
      const ImageMetrics m = CompareImages(reference.pinhole[k], reference.emulated_truth[k]);
      WritePng(dir / "eyes" / fmt::format("eye_{}_pinhole_vs_emulated.png", k),
               ImageGrid({reference.pinhole[k], reference.emulated_truth[k]}, 2, 0));
      eyes.push_back({{"eye_mm", {eye.x(), eye.y(), eye.z()}}, {"psnr", m.psnr_db}, {"ssim", m.ssim}, {"rmse", m.rmse}});
      std::printf("%-24s %10.2f %8.4f\n", EyeLabel(eye).c_str(), m.psnr_db, m.ssim);
  }
  summary["emulated_vs_pinhole"] = eyes;
  }

  void PlainConversion() {
    const QualityReference& reference = *this->reference;
    // Plain conversion of the capture's first frame (thesis 2.7.3), seen by the same eyes.
    capture.emplace(OpenCapture(dir / "capture"));
    display_from_world = CaptureDisplayFromWorld(*capture, d);
    Timer timer;
    table.emplace(ConversionTable::Build({&d, &capture->rig, display_from_world}, 0, d.num_modules()));
    table_s = timer.ElapsedSeconds();
    const GatherPlan plan(*table, capture->rig);
    table_total_s = timer.ElapsedSeconds();
    frame0 = ReadCaptureFrame(*capture, 0);
    timer.Restart();
    ModuleImages converted;
    converted.images.resize(static_cast<size_t>(d.num_modules()));
    {
      ProgressReporter progress("plain conversion", d.num_modules());
      for (int m = 0; m < d.num_modules(); ++m) {
        plan.Convert(m, frame0, &converted.images[static_cast<size_t>(m)]);
        progress.Advance();
      }
    }
    convert_s = timer.ElapsedSeconds();
    {
      StagingFolder staging(dir / "converted", output_kind::kModuleImages);
      for (int m = 0; m < d.num_modules(); ++m) {
        WritePng(staging.path() / fmt::format("module_{:03d}.png", m), converted.images[static_cast<size_t>(m)]);
      }
      staging.Commit();
  }
  const ViewScores plain = ScoreModuleImages(d, converted, reference, Quality());
  plain_scores = plain;
  nlohmann::json plain_eyes = nlohmann::json::array();
  std::printf("\nplain conversion of the %s capture (%zu cameras), emulated\n%-24s %12s %8s %14s %8s\n",
              rig.name.c_str(), rig.cameras.size(), "eye (mm)", "vs truth dB", "SSIM", "vs pinhole dB", "SSIM");
  for (size_t k = 0; k < reference.eyes.size(); ++k) {
    const EyeQuality& e = plain.eyes[k];
    WritePng(dir / "eyes" / fmt::format("eye_{}_truth_vs_plain.png", k),
             ImageGrid({reference.emulated_truth[k], plain.views[k]}, 2, 0));
    plain_eyes.push_back({{"eye_mm", {e.eye.x(), e.eye.y(), e.eye.z()}},
                          {"vs_truth", {{"psnr", e.vs_truth.psnr_db}, {"ssim", e.vs_truth.ssim}}},
                          {"vs_pinhole", {{"psnr", e.vs_pinhole.psnr_db}, {"ssim", e.vs_pinhole.ssim}}}});
    std::printf("%-24s %12.2f %8.4f %14.2f %8.4f\n", EyeLabel(e.eye).c_str(), e.vs_truth.psnr_db, e.vs_truth.ssim,
                e.vs_pinhole.psnr_db, e.vs_pinhole.ssim);
  }
  summary["plain_conversion"] = {{"table_build_s", table_s},
                                 {"table_and_plan_s", table_total_s},
                                 {"table_mb", table->bytes() / 1e6},
                                 {"convert_s", convert_s},
                                 {"folder", "converted"},
                                 {"cameras_needed", CamerasNeeded(d)},
                                 {"mean_vs_truth", {{"psnr", plain.mean_vs_truth.psnr_db}, {"ssim", plain.mean_vs_truth.ssim}}},
                                 {"mean_vs_pinhole", {{"psnr", plain.mean_vs_pinhole.psnr_db}, {"ssim", plain.mean_vs_pinhole.ssim}}},
                                 {"eyes", plain_eyes}};
  }

  // All-in-focus conversion of the same frame (thesis 4.5.2): depth along every display ray,
  // scored like plain by the same eyes; the central module's depth beside the ray tracer's.
  void AllInFocusConversion() {
    const QualityReference& reference = *this->reference;
    Timer timer;
    // One frame of all 72 modules: each module's plan is built, used and dropped.
    AllInFocusConverter converter({&d, &capture->rig, display_from_world}, 0, d.num_modules(), AllInFocusOptions(),
                                  AllInFocusConverter::Plans::kPerCall);
    converter.Prepare(frame0);
    ModuleImages converted;
    converted.images.resize(static_cast<size_t>(d.num_modules()));
    const int centre = d.num_modules() / 2;
    cv::Mat centre_depth;
    std::string depth_picture;
    {
      StagingFolder staging(dir / "all_in_focus", output_kind::kModuleImages);
      DepthSweepResult r;
      ProgressReporter progress("all-in-focus conversion", d.num_modules());
      for (int m = 0; m < d.num_modules(); ++m) {
        converter.Convert(m, &r);
        converted.images[static_cast<size_t>(m)] = r.colour.clone();
        if (m == centre) centre_depth = r.depth.clone();
        progress.Advance();
      }
      progress.Done();
      aif_convert_s = timer.ElapsedSeconds();
      for (int m = 0; m < d.num_modules(); ++m) {
        WritePng(staging.path() / fmt::format("module_{:03d}.png", m), converted.images[static_cast<size_t>(m)]);
      }
      const cv::Mat true_depth = ReadImage(dir / "modules" / fmt::format("module_{:03d}.depth.pfm", centre), cv::IMREAD_UNCHANGED);
      depth_picture = fmt::format("depth_module_{:03d}_found_vs_true.png", centre);
      const double near = converter.depth_max_mm(), far = converter.depth_min_mm();
      WritePng(staging.path() / depth_picture, ImageGrid({DepthPicture(centre_depth, near, far), DepthPicture(true_depth, near, far)}, 2, 0));
      staging.Commit();
    }
    const ViewScores aif = ScoreModuleImages(d, converted, reference, Quality());
    nlohmann::json eyes = nlohmann::json::array();
    std::printf("\nall-in-focus conversion of the same frame (depth along every display ray), emulated\n%-24s %12s %8s "
                "%14s %8s\n",
                "eye (mm)", "vs truth dB", "SSIM", "plain dB", "SSIM");
    for (size_t k = 0; k < reference.eyes.size(); ++k) {
      const EyeQuality& e = aif.eyes[k];
      WritePng(dir / "eyes" / fmt::format("eye_{}_truth_vs_plain_vs_all_in_focus.png", k),
               ImageGrid({reference.emulated_truth[k], plain_scores.views[k], aif.views[k]}, 3, 0));
      eyes.push_back({{"eye_mm", {e.eye.x(), e.eye.y(), e.eye.z()}},
                      {"vs_truth", {{"psnr", e.vs_truth.psnr_db}, {"ssim", e.vs_truth.ssim}}},
                      {"vs_pinhole", {{"psnr", e.vs_pinhole.psnr_db}, {"ssim", e.vs_pinhole.ssim}}}});
      std::printf("%-24s %12.2f %8.4f %14.2f %8.4f\n", EyeLabel(e.eye).c_str(), e.vs_truth.psnr_db, e.vs_truth.ssim,
                  plain_scores.eyes[k].vs_truth.psnr_db, plain_scores.eyes[k].vs_truth.ssim);
    }
    summary["all_in_focus_conversion"] = {
        {"convert_s_including_plans", aif_convert_s},
        {"folder", "all_in_focus"},
        {"depth_picture", "all_in_focus/" + depth_picture},
        {"options", AllInFocusOptionsToJson(converter.options())},
        {"mean_vs_truth", {{"psnr", aif.mean_vs_truth.psnr_db}, {"ssim", aif.mean_vs_truth.ssim}}},
        {"eyes", eyes}};
  }

  // Depth retargeting (docs/retargeting.md): the adaptive function of the scene at the
  // screen-filling scale, its curve, Table 4.1's row (central view, s(z) blur model), and the
  // adaptive light field ray traced through it with its emulated central view.
  void Retargeting() {
    Timer timer;
    const RetargetRanges ranges = SceneRetargetRanges(scene, d);
    const RetargetOptions options;
    const DepthSaliency saliency = SceneSaliency(scene, d, ranges, options.saliency);
    RetargetQualityOptions qo;
    qo.optical = false;
    qo.eyes = 1;
    const RetargetReference ref = MakeRetargetReference(scene, d, qo);
    std::vector<NamedRetarget> curves;
    nlohmann::json row;
    std::printf("\ndepth retargeting of %s (placed depth %.0f … %.0f mm into %.0f … %.0f mm): central view SSIM / RMSE, "
                "s(z) blur model (thesis Table 4.1)\n",
                scene.name.c_str(), ranges.scene_far, ranges.scene_near, ranges.display_far, ranges.display_near);
    std::optional<DepthRetarget> adaptive;
    for (RetargetMode m : {RetargetMode::kFill, RetargetMode::kLinear, RetargetMode::kLog, RetargetMode::kAdaptive}) {
      const RetargetResult r = MakeRetarget(m, d, ranges, saliency, options);
      const RetargetQuality q = ScoreRetarget(scene, d, &r.retarget, ref, qo);
      std::printf("  %-9s %.4f / %.2f\n", RetargetModeName(m), q.blur_central.ssim, q.blur_central.rmse);
      row[RetargetModeName(m)] = {{"ssim", q.blur_central.ssim}, {"rmse", q.blur_central.rmse}};
      if (m != RetargetMode::kFill) curves.push_back({RetargetModeName(m), r.retarget});
      if (m == RetargetMode::kAdaptive) {
        adaptive = r.retarget;
        WriteJsonFile(dir / "retarget" / "analysis.json",
                      RetargetAnalysisJson(m, ranges, r, options.saliency.clusters));
      }
    }
    WritePng(dir / "retarget" / "curves.png", PlotRetargetCurves(ranges, curves, &saliency));
    WritePng(dir / "retarget" / "histograms.png", PlotDepthHistograms(ranges, saliency, curves));
    summary["retargeting"] = {{"scene_depth_range", {ranges.scene_far, ranges.scene_near}},
                              {"table_4_1_blur_model", row},
                              {"folder", "retarget"}};
    if (!o.quick) {
      // One ray a pixel, as MakeRetargetReference's truth and docs/retargeting.md's figures.
      WriteDisplayRender(scene, d, 0, d.num_modules(), dir / "retarget" / "adaptive_modules", &*adaptive);
      const cv::Mat view = Emulator(d).Render(LoadModuleImages(dir / "retarget" / "adaptive_modules", d), d.observer()).image;
      const ImageMetrics optical = CompareImages(ref.placed[0], view);
      WritePng(dir / "retarget" / "adaptive_central_truth_vs_emulated.png", ImageGrid({ref.placed[0], view}, 2, 0));
      std::printf("  adaptive, optical emulator: %.4f / %.2f (%d modules traced through the function)\n", optical.ssim,
                  optical.rmse, d.num_modules());
      summary["retargeting"]["adaptive_optical"] = {{"ssim", optical.ssim}, {"rmse", optical.rmse}};
    }
    summary["retargeting"]["seconds"] = timer.ElapsedSeconds();
  }

  void DataReduction() {
    // What of the capture has to travel (thesis 3.6): usage masks, the packed raw 3D frames,
    // H.264 coded.
    const CaptureCodingReport coding =
        EncodeCapture(d, *capture, display_from_world, PackMode::kMask, 0, Frames(), H264Options());
    std::vector<cv::Mat> masks;
    for (const cv::Mat& m : coding.usage.display.masks) {
      cv::Mat half;
      cv::resize(m, half, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
      masks.push_back(half);
  }
  WritePng(dir / "reduction" / "masks.png", ImageGrid(masks, 6));
  summary["data_reduction"] = CaptureCodingJson(coding, d, capture->rig);
  summary["data_reduction"]["masks_picture"] = "reduction/masks.png";
  std::printf("\ndata reduction for %s → %s over %d frames\n", rig.name.c_str(), d.name().c_str(), Frames());
  std::printf("  camera pixels used     %.1f%% (%d of %zu views)\n", 100 * coding.usage.display.UsedFraction(),
              coding.usage.display.ViewsUsed(), rig.cameras.size());
  std::printf("  raw multiview frame    %.2f MB, packed %.2f MB, JPEG %.3f MB\n", coding.raw_bytes_per_frame_full / 1e6,
              coding.raw_bytes_per_frame_packed / 1e6, coding.jpeg_bytes_per_frame / 1e6);
  std::printf("  H.264 coded frame      %.1f KB (%.2f Mbit/s at 25 fps), PSNR %.2f dB end to end (%.2f dB over "
              "the used pixels)\n",
              coding.coding.coded_bytes_per_frame / 1e3, coding.coding.bitrate_mbps, coding.end_to_end_psnr_db,
              coding.psnr_used_pixels_db);
  }

  // A short live run (docs/cluster.md): a front end and two render nodes over ipc, the demo
  // capture's 25 frames at 25 frames/s on per-node H.264 streams, every frame accounted for.
  void LiveCluster() {
    ClusterRunOptions o;
    o.nodes = 2;
    o.front_end.fps = 25.0;
    o.front_end.coding.reduction = StreamReduction::kNode;
    o.front_end.coding.codec = FrameCodec::kH264;
    CaptureFrameSource source(*capture);
    const nlohmann::json j = RunCluster(d, source, display_from_world, o);
    summary["live_cluster"] = j;
    std::printf("\nlive cluster: front end + %d nodes over %s, %llu frames sent on per-node H.264 streams "
                "(%.1f KB a frame for both)\n",
                o.nodes, j["endpoint"].get<std::string>().c_str(),
                static_cast<unsigned long long>(j["front_end"]["sent"].get<uint64_t>()),
                j["front_end"]["bytes_per_frame_total"].get<double>() / 1e3);
    PrintLiveNodes(j["nodes"]);
  }

  // The thesis' live setup (4.5, 8.1.2): the same capture through the front end's adaptive
  // retargeting into two all-in-focus nodes, 8 frames at 4 frames/s (--quick: 4), read into
  // memory first as cameras deliver them; each node's frame rate and latency.
  void LiveAllInFocus() {
    ClusterRunOptions o;
    o.nodes = 2;
    o.front_end.fps = 4.0;
    o.front_end.count = this->o.quick ? 4 : 8;
    o.node.all_in_focus = true;
    o.node.placed_for_retarget = true;
    Sim3d placed_from_world;
    RetargetChoice choice;
    choice.mode = RetargetMode::kAdaptive;
    o.front_end.retarget =
        FrontEndRetargetOf(choice, d, *capture, "the demo's capture", o.node.all_in_focus_options.sweep, &placed_from_world);
    CaptureFrameSource source(*capture, /*preload=*/true);
    nlohmann::json j = RunCluster(d, source, placed_from_world, o);
    double slowest = std::numeric_limits<double>::infinity();
    for (const auto& n : j["nodes"]) slowest = std::min(slowest, n.value("fps", 0.0));
    j["slowest_node_fps"] = slowest;
    summary["live_all_in_focus"] = j;
    std::printf("\nlive all-in-focus: front end (adaptive retargeting from the cameras) + %d all-in-focus nodes, %llu "
                "frames sent at %.0f frames/s\n",
                o.nodes, static_cast<unsigned long long>(j["front_end"]["sent"].get<uint64_t>()), o.front_end.fps);
    PrintLiveNodes(j["nodes"]);
  }

  void ParallaxAndSummary() {
    const Emulator emulator(d);
    std::vector<cv::Mat> frames;
    for (const Eigen::Vector3d& eye : ObserverLineEyes(d, o.quick ? 10 : 50)) frames.push_back(emulator.Render(images, eye).image);
    WriteMp4(dir / "parallax.mp4", frames, 25.0);
    WriteJsonFile(dir / "summary.json", summary);
    WriteDemoReport(dir, summary);
    output.Commit();
    std::printf("\ncapture: %zu cameras of %s in %.2f s -> %s/capture\n", rig.cameras.size(), rig.name.c_str(),
                capture_s, shown.c_str());
    std::printf("module images: %d modules (%.1f M rays, %d a pixel) in %.2f s with file writes -> %s/modules\n",
                d.num_modules(), rays / 1e6, o.pixel_samples * o.pixel_samples, modules_s, shown.c_str());
    std::printf("plain conversion: table for %d modules in %.2f s (%.0f MB; with its gather plan %.2f s), one "
                "frame converted in %.3f s (%.1f ms per module)\n",
                d.num_modules(), table_s, table->bytes() / 1e6, table_total_s, convert_s,
                1e3 * convert_s / d.num_modules());
    std::printf("all-in-focus conversion: one frame converted in %.2f s (%.0f ms per module, each module's rays "
                "planned and the camera pyramids included)\n",
                aif_convert_s, 1e3 * aif_convert_s / d.num_modules());
    std::printf("wrote %s: display.txt, display.json, display_geometry.png, view_centre.png, converted/, "
                "all_in_focus/ (with the central module's depth found | true), eyes/ (pinhole | emulated, truth | plain, "
                "truth | plain | all-in-focus), retarget/ (curves, histograms, analysis, the adaptive modules), "
                "reduction/masks.png, parallax.mp4, summary.json, metrics.json\n",
                shown.c_str());
    PrintMetricsTable();
    std::printf("report: %s/index.html\n", shown.c_str());
  }

  // The run's figures in one table at the end (all of them are in summary.json and the report).
  void PrintMetricsTable() const {
    const auto number = [](const nlohmann::json& j, std::initializer_list<const char*> path) -> std::optional<double> {
      const nlohmann::json& at = SummaryAt(j, path);
      return at.is_number() ? std::optional<double>(at.get<double>()) : std::nullopt;
    };
    std::printf("\n%-52s %s\n", "metric", "value");
    const auto row = [&](const char* name, std::optional<double> v, const char* format) {
      if (v) std::printf("%-52s %s\n", name, fmt::format(fmt::runtime(format), *v).c_str());
    };
    if (summary.contains("emulated_vs_pinhole") && !summary["emulated_vs_pinhole"].empty()) {
      double psnr = 0;
      for (const auto& e : summary["emulated_vs_pinhole"]) psnr += e.value("psnr", 0.0);
      row("emulated vs ray-traced truth, mean PSNR (dB)", psnr / static_cast<double>(summary["emulated_vs_pinhole"].size()), "{:.2f}");
    }
    row("plain conversion vs truth, mean PSNR (dB)", number(summary, {"plain_conversion", "mean_vs_truth", "psnr"}), "{:.2f}");
    row("all-in-focus conversion vs truth, mean PSNR (dB)", number(summary, {"all_in_focus_conversion", "mean_vs_truth", "psnr"}), "{:.2f}");
    for (const char* m : {"fill", "linear", "adaptive"}) {
      row(fmt::format("retargeting {}, central view SSIM (blur model)", m).c_str(),
          number(summary, {"retargeting", "table_4_1_blur_model", m, "ssim"}), "{:.4f}");
    }
    if (const auto used = number(summary, {"data_reduction", "used_fraction"})) row("camera pixels the display uses (%)", 100 * *used, "{:.1f}");
    row("H.264 coded bytes per frame", number(summary, {"data_reduction", "coded_bytes_per_frame"}), "{:.0f}");
    row("end-to-end PSNR after coding (dB)", number(summary, {"data_reduction", "end_to_end_psnr_db"}), "{:.2f}");
    row("live cluster: frames sent", number(summary, {"live_cluster", "front_end", "sent"}), "{:.0f}");
    row("live cluster: frames lost", number(summary, {"live_cluster", "lost"}), "{:.0f}");
    row("live all-in-focus (adaptive retargeting): slowest node's frames/s",
        number(summary, {"live_all_in_focus", "slowest_node_fps"}), "{:.2f}");
    row("live all-in-focus: frames lost", number(summary, {"live_all_in_focus", "lost"}), "{:.0f}");
  }

  // What the steps share.
  const DemoOptions o;
  StagingFolder output;
  const std::filesystem::path& dir;
  const std::filesystem::path& shown;
  const Display d;
  Scene scene;
  nlohmann::json summary;
  Rig rig;
  double capture_s = 0, modules_s = 0, rays = 0;
  ModuleImages images;
  std::optional<QualityReference> reference;
  std::optional<CaptureFolder> capture;
  Sim3d display_from_world;
  std::optional<ConversionTable> table;
  double table_s = 0, table_total_s = 0, convert_s = 0;
  std::vector<cv::Mat> frame0;  // the capture's first frame, converted both ways
  ViewScores plain_scores;
  double aif_convert_s = 0;
};

}  // namespace

void AddDemoCommand(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* demo = app.add_subcommand("demo", "Run the main job on the built-in default display and scene");
  demo->add_option("--out", o->out, "Output folder")->capture_default_str();
  demo->add_option("--display", o->display, "Display preset or JSON file")->capture_default_str();
  demo->add_option("--scene", o->scene, "Scene")->capture_default_str();
  demo->add_option("--rig", o->rig, "Capture rig preset or JSON file")->capture_default_str();
  AddPixelSamplesOption(demo, &o->pixel_samples);
  demo->add_flag("--quick", o->quick, "A reduced run: 5 frames, no retargeted module images, 10 parallax eyes (what the tests run)");
  demo->callback([o] { DemoRun(*o).Run(); });
}

}  // namespace lfd::cli
