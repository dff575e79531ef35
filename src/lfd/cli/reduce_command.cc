// lfd reduce analyze | fov-study: display-aware data reduction (thesis 3.5–3.6).
#include <cstdio>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/display/display_json.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/transmit/capture_coding.h"
#include "lfd/transmit/frame_packing.h"
#include "lfd/transmit/usage_masks.h"
#include "lfd/transmit/video_coding.h"
#include "lfd/util/json.h"
#include "lfd/util/progress.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/image_grid.h"
#include "lfd/util/image_io.h"
#include "lfd/util/log.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {

void WriteMasks(const UsageAnalysis& a, const Rig& rig, const std::filesystem::path& out, bool per_node) {
  StagingFolder staging(out);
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

Sim3d Placement(const Display& d, const CaptureFolder& capture, bool rig_matched) {
  return rig_matched ? RigMatchedDisplayFromWorld(capture.rig, d) : CaptureDisplayFromWorld(capture, d);
}

PackMode ParsePackMode(const std::string& mode) { return mode == "mask" ? PackMode::kMask : PackMode::kBoundingBox; }

}  // namespace

void AddReduceCommands(CLI::App& app) {
  CLI::App* reduce = app.add_subcommand("reduce", "Display-aware data reduction");
  reduce->require_subcommand(1);

  struct AnalyzeArgs {
    std::string display, rig, masks_out;
    bool per_node = false, json = false;
  };
  auto a = std::make_shared<AnalyzeArgs>();
  CLI::App* analyze = reduce->add_subcommand("analyze", "Which camera pixels the display reads: usage masks");
  analyze->add_option("--display", a->display, "Display preset or JSON file")->required();
  analyze->add_option("--rig", a->rig, "Rig preset, rig JSON file, or capture folder's rig.json")->required();
  analyze->add_flag("--per-node", a->per_node, "Also report (and write masks for) every render node");
  analyze->add_flag("--json", a->json, "Print one JSON object");
  analyze->add_option("--masks-out", a->masks_out, "Write the masks (PNG per camera) to this folder");
  analyze->callback([a] {
    ScopedTimer timer("reduce analyze");
    const Display d = LoadDisplay(a->display);
    const Rig rig = LoadRig(a->rig);
    const UsageAnalysis analysis = AnalyzeUsage({&d, &rig, RigMatchedDisplayFromWorld(rig, d)});
    nlohmann::json j = UsageJson(analysis, d, rig);
    if (!a->per_node) j.erase("per_node");
    if (!a->masks_out.empty()) WriteMasks(analysis, rig, a->masks_out, a->per_node);
    if (a->json) {
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::printf("display %s, rig %s (%zu cameras)\n", d.name().c_str(), rig.name.c_str(), rig.cameras.size());
    std::printf("  views used            %d\n", analysis.display.ViewsUsed());
    std::printf("  camera pixels used    %.1f%% (%.1f%% can be dropped before transmission)\n",
                100 * analysis.display.UsedFraction(), 100 * (1 - analysis.display.UsedFraction()));
    std::printf("  per node (mean)       %.1f views, %.1f%% of pixels\n", j["mean_views_per_node"].get<double>(),
                100 * j["mean_used_fraction_per_node"].get<double>());
    if (a->per_node) {
      for (const auto& n : j["per_node"]) {
        std::printf("  node %2d modules %d:%d  %d views, %.1f%%\n", n["node"].get<int>(), n["modules"][0].get<int>(),
                    n["modules"][1].get<int>(), n["views_used"].get<int>(), 100 * n["used_fraction"].get<double>());
      }
    }
  });

  struct EncodeArgs {
    std::string display, capture, pack = "mask", frames, preset = "veryfast";
    int crf = 23, bitrate_kbps = 0;
    bool json = false, rig_matched = false;
  };
  auto e = std::make_shared<EncodeArgs>();
  CLI::App* encode = reduce->add_subcommand(
      "encode", "Pack the used camera pixels of a capture into raw 3D frames, H.264-code them and report");
  encode->add_option("--display", e->display, "Display preset or JSON file")->required();
  encode->add_option("--capture", e->capture, "Capture folder")->required();
  encode->add_option("--pack", e->pack, "mask: unused pixels zeroed; bbox: whole bounding boxes")
      ->check(CLI::IsMember({"mask", "bbox"}))
      ->capture_default_str();
  encode->add_option("--frames", e->frames, "Frame range FIRST:LAST (default all)");
  encode->add_option("--crf", e->crf, "x264 constant rate factor")->check(CLI::Range(0, 51))->capture_default_str();
  encode->add_option("--bitrate", e->bitrate_kbps, "Average bitrate in kbit/s instead of CRF")->check(CLI::NonNegativeNumber);
  encode->add_option("--preset", e->preset, "x264 speed preset (ultrafast … veryslow)")
      ->check(CLI::IsMember(X264Presets()))
      ->capture_default_str();
  encode->add_flag("--rig-matched", e->rig_matched, "Place the rig on the observer line instead of the capture's placement");
  encode->add_flag("--json", e->json, "Print one JSON object");
  encode->callback([e] {
    ScopedTimer timer("reduce encode");
    const Display d = LoadDisplay(e->display);
    const CaptureFolder capture = OpenCapture(e->capture);
    auto [f0, f1] = std::pair<int, int>(0, capture.frames);
    if (!e->frames.empty()) std::tie(f0, f1) = ParseRange("--frames", e->frames);
    H264Options options;
    options.crf = e->crf;
    options.bitrate_kbps = e->bitrate_kbps;
    options.preset = e->preset;
    const CaptureCodingReport report =
        EncodeCapture(d, capture, Placement(d, capture, e->rig_matched), ParsePackMode(e->pack), f0, f1, options);
    const CodingReport& r = report.coding;
    const PackLayout& layout = report.layout;
    nlohmann::json j = CaptureCodingJson(report, d, capture.rig);
    j["crf"] = e->bitrate_kbps > 0 ? nlohmann::json() : nlohmann::json(e->crf);
    j["preset"] = e->preset;
    j["layout"] = layout.ToJson();
    if (e->json) {
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::printf("%s → %s, %d frames, %s packing\n", capture.rig.name.c_str(), d.name().c_str(), report.frames,
                e->pack.c_str());
    std::printf("  camera pixels used        %.1f%% (%d views)\n", 100 * report.usage.display.UsedFraction(),
                report.usage.display.ViewsUsed());
    std::printf("  raw multiview frame       %.2f MB (packed: %.2f MB, %d×%d)\n", report.raw_bytes_per_frame_full / 1e6,
                report.raw_bytes_per_frame_packed / 1e6, layout.width, layout.height);
    std::printf("  JPEG multiview frame      %.3f MB (all cameras, quality 90)\n", report.jpeg_bytes_per_frame / 1e6);
    std::printf("  H.264 coded frame         %.1f KB, %.2f Mbit/s at 25 fps, PSNR %.2f dB, %.0f frames/s encoded\n",
                r.coded_bytes_per_frame / 1e3, r.bitrate_mbps, r.psnr_db, r.encode_fps);
  });

  struct PackArgs {
    std::string display, capture, out, pack = "mask";
    int frame = 0;
    bool rig_matched = false;
  };
  auto pk = std::make_shared<PackArgs>();
  CLI::App* pack = reduce->add_subcommand("pack", "Pack one capture frame's used pixels into a raw 3D frame");
  pack->add_option("--display", pk->display, "Display preset or JSON file")->required();
  pack->add_option("--capture", pk->capture, "Capture folder")->required();
  pack->add_option("--frame", pk->frame, "Frame index")->check(CLI::NonNegativeNumber)->capture_default_str();
  pack->add_option("--pack", pk->pack, "mask or bbox")->check(CLI::IsMember({"mask", "bbox"}))->capture_default_str();
  pack->add_flag("--rig-matched", pk->rig_matched, "Place the rig on the observer line");
  pack->add_option("--out", pk->out, "Output folder: packed.png and layout.json")->required();
  pack->callback([pk] {
    const Display d = LoadDisplay(pk->display);
    const CaptureFolder capture = OpenCapture(pk->capture);
    CaptureCodingReport plan;
    PlanCapturePacking(d, capture, Placement(d, capture, pk->rig_matched), ParsePackMode(pk->pack), &plan);
    const PackLayout& layout = plan.layout;
    const cv::Mat packed = PackFrame(layout, plan.usage.display, ReadCaptureFrame(capture, pk->frame));
    StagingFolder staging(pk->out);
    WritePng(staging.path() / "packed.png", packed);
    PackLayout named = layout;
    for (const Camera& c : capture.rig.cameras) named.camera_names.push_back(c.name);
    WriteJsonFile(staging.path() / "layout.json", named.ToJson());
    staging.Commit();
    spdlog::info("wrote {} ({}×{} packed frame, {:.1f}% of the camera pixels)", pk->out, layout.width, layout.height,
                 100.0 * layout.width * layout.height / [&] {
                   double t = 0;
                   for (const Camera& c : capture.rig.cameras) t += 1.0 * c.width * c.height;
                   return t;
                 }());
  });

  struct UnpackArgs {
    std::string in, out;
  };
  auto up = std::make_shared<UnpackArgs>();
  CLI::App* unpack = reduce->add_subcommand("unpack", "Unpack a raw 3D frame into full-size camera images");
  unpack->add_option("packed", up->in, "Folder written by reduce pack (packed.png, layout.json)")->required();
  unpack->add_option("--out", up->out, "Output folder: one PNG per camera")->required();
  unpack->callback([up] {
    const std::filesystem::path folder(up->in);
    const PackLayout layout = PackLayout::FromJson(JsonValue::Load(folder / "layout.json"));
    StagingFolder staging(up->out);
    const std::vector<cv::Mat> cameras = UnpackFrame(layout, ReadImage(folder / "packed.png", cv::IMREAD_COLOR));
    for (size_t i = 0; i < cameras.size(); ++i) {
      const std::string name = layout.camera_names.empty() ? fmt::format("cam{:03d}", i) : layout.camera_names[i];
      WritePng(staging.path() / (name + ".png"), cameras[i]);
    }
    staging.Commit();
    spdlog::info("wrote {} ({} cameras)", up->out, cameras.size());
  });

  struct StudyArgs {
    std::string rig = "arc180", picture;
    bool json = false;
  };
  auto s = std::make_shared<StudyArgs>();
  CLI::App* study = reduce->add_subcommand(
      "fov-study", "Thesis Table 3.1: views used by displays of 27°…89° FOV (fov27…fov89) from one rig");
  study->add_option("--rig", s->rig, "Rig (default arc180: 180 cameras 1° apart)")->capture_default_str();
  study->add_flag("--json", s->json, "Print one JSON object");
  study->add_option("--picture", s->picture,
                    "Write masks for fov27, fov59, fov89 side by side (PNG): the central camera (top) and the "
                    "camera 20 cameras to its right (bottom)");
  study->callback([s] {
    ScopedTimer timer("reduce fov-study");
    const Rig rig = LoadRig(s->rig);
    const int thesis[] = {42, 44, 46, 48, 50, 52, 54};
    const char* names[] = {"fov27", "fov38", "fov48", "fov59", "fov69", "fov79", "fov89"};
    nlohmann::json rows = nlohmann::json::array();
    std::vector<cv::Mat> central, side;
    if (!s->json) std::printf("%-8s %10s %12s %16s %18s\n", "display", "FOV (deg)", "views used", "thesis (T. 3.1)", "mean views/node");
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
      if (!s->json) {
        std::printf("%-8s %10.1f %12d %16d %18.1f\n", names[i], d.fov_deg(), a.display.ViewsUsed(), thesis[i],
                    j["mean_views_per_node"].get<double>());
        std::fflush(stdout);
      }
      if (i == 0 || i == 3 || i == 6) {
        central.push_back(a.display.masks[rig.cameras.size() / 2]);
        side.push_back(a.display.masks[std::min(rig.cameras.size() - 1, rig.cameras.size() / 2 + 20)]);
      }
    }
    if (!s->picture.empty()) {
      std::vector<cv::Mat> masks = central;
      masks.insert(masks.end(), side.begin(), side.end());
      const cv::Mat picture = ImageGrid(masks, static_cast<int>(central.size()));
      WritePng(s->picture, picture);
    }
    if (s->json) std::printf("%s\n", nlohmann::json({{"rig", rig.name}, {"rows", rows}}).dump(2).c_str());
  });
}

}  // namespace lfd::cli
