// lfd reduce pack | unpack: one capture frame's used pixels as a raw 3D frame (thesis 3.6) and
// back to full-size camera images.
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "lfd/cli/commands.h"
#include "lfd/cli/reduce_commands.h"
#include "lfd/display/display_json.h"
#include "lfd/transmit/capture_coding.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/log.h"

namespace lfd::cli {
namespace {

struct PackOptions {
  std::string display, capture;
  std::string out_folder;  // packed.png and layout.json
  std::string pack_mode = "mask";
  int frame = 0;
  bool rig_matched = false;
};

void RunPack(const PackOptions& o) {
  RequireReplaceableOutputFolder(o.out_folder, output_kind::kPackedFrame);
  const Display d = LoadDisplay(o.display);
  const CaptureFolder capture = OpenCapture(o.capture);
  CaptureCodingReport plan;
  PlanCapturePacking(d, capture, CapturePlacement(d, capture, o.rig_matched), ParsePackMode(o.pack_mode), &plan);
  PackLayout layout = plan.layout;
  for (const Camera& c : capture.rig.cameras) layout.camera_names.push_back(c.name);
  const cv::Mat packed = PackFrame(layout, plan.usage.display, ReadCaptureFrame(capture, o.frame));
  StagingFolder staging(o.out_folder, output_kind::kPackedFrame);
  WritePng(staging.path() / "packed.png", packed);
  WriteJsonFile(staging.path() / "layout.json", layout.ToJson());
  staging.Commit();
  double camera_pixels = 0;
  for (const Camera& c : capture.rig.cameras) camera_pixels += 1.0 * c.width * c.height;
  spdlog::info("wrote {} ({}×{} packed frame, {:.1f}% of the camera pixels)", o.out_folder, layout.width,
               layout.height, 100.0 * layout.width * layout.height / camera_pixels);
}

struct UnpackOptions {
  std::string packed_folder;  // written by reduce pack
  std::string out_folder;     // one PNG per camera
};

void RunUnpack(const UnpackOptions& o) {
  const std::filesystem::path folder(o.packed_folder);
  const PackLayout layout = PackLayout::FromJson(JsonValue::Load(folder / "layout.json"));
  StagingFolder staging(o.out_folder, output_kind::kUnpackedFrame);
  const std::vector<cv::Mat> cameras = UnpackFrame(layout, ReadImage(folder / "packed.png", cv::IMREAD_COLOR));
  for (size_t i = 0; i < cameras.size(); ++i) {
    const std::string name = layout.camera_names.empty() ? fmt::format("cam{:03d}", i) : layout.camera_names[i];
    WritePng(staging.path() / (name + ".png"), cameras[i]);
  }
  staging.Commit();
  spdlog::info("wrote {} ({} cameras)", o.out_folder, cameras.size());
}

}  // namespace

void AddReducePackCommand(CLI::App& reduce) {
  auto o = std::make_shared<PackOptions>();
  CLI::App* pack = reduce.add_subcommand("pack", "Pack one capture frame's used pixels into a raw 3D frame");
  pack->add_option("--display", o->display, "Display preset or JSON file")->required();
  pack->add_option("--capture", o->capture, "Capture folder")->required();
  pack->add_option("--frame", o->frame, "Frame index")->check(CLI::NonNegativeNumber)->capture_default_str();
  pack->add_option("--pack", o->pack_mode, "mask or bbox")->check(CLI::IsMember({"mask", "bbox"}))->capture_default_str();
  pack->add_flag("--rig-matched", o->rig_matched, "Place the rig on the observer line");
  pack->add_option("--out", o->out_folder, "Output folder: packed.png and layout.json")->required();
  pack->callback([o] { RunPack(*o); });
}

void AddReduceUnpackCommand(CLI::App& reduce) {
  auto o = std::make_shared<UnpackOptions>();
  CLI::App* unpack = reduce.add_subcommand("unpack", "Unpack a raw 3D frame into full-size camera images");
  unpack->add_option("packed", o->packed_folder, "Folder written by reduce pack (packed.png, layout.json)")->required();
  unpack->add_option("--out", o->out_folder, "Output folder: one PNG per camera")->required();
  unpack->callback([o] { RunUnpack(*o); });
}

}  // namespace lfd::cli
