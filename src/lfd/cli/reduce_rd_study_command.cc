// lfd reduce rd-study: the bandwidth saving of display-aware reduction as rate–distortion
// (thesis 3.6–3.7): the packed stream against all views tiled in one stream and one stream per
// camera, at several CRFs, quality measured end to end; the saving as a Bjøntegaard delta rate.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "lfd/cli/commands.h"
#include "lfd/cli/reduce_commands.h"
#include "lfd/display/display_json.h"
#include "lfd/transmit/rate_distortion.h"
#include "lfd/transmit/video_coding.h"
#include "lfd/util/file_io.h"
#include "lfd/util/image_io.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {

struct RdStudyOptions {
  std::string display, capture;
  std::string frames;   // FIRST:LAST, default the first 25 (one GOP)
  std::string picture;  // bitrate against end-to-end PSNR, PNG or JPEG
  RateDistortionOptions study;
  std::string pack_mode = "mask";
  bool rig_matched = false;
  bool json = false;
};

std::string Percent(const std::optional<double>& v) { return v ? fmt::format("{:+.1f}%", *v) : "n/a (no overlap)"; }

void RunRdStudy(RdStudyOptions o) {
  ScopedTimer timer("reduce rd-study");
  const Display d = LoadDisplay(o.display);
  const CaptureFolder capture = OpenCapture(o.capture);
  auto [first, last] = std::pair<int, int>(0, std::min(capture.frames, 25));
  if (!o.frames.empty()) std::tie(first, last) = ParseRange("--frames", o.frames);
  o.study.pack_mode = ParsePackMode(o.pack_mode);
  const RateDistortionStudy s =
      StudyRateDistortion(d, capture, CapturePlacement(d, capture, o.rig_matched), first, last, o.study);
  if (!o.picture.empty()) {
    WritePicture(o.picture, PlotRateDistortion(s, fmt::format("{} -> {}, {} frames", capture.rig.name, d.name(), s.frames)));
  }
  nlohmann::json j = RateDistortionJson(s);
  j["display"] = d.name();
  j["rig"] = capture.rig.name;
  j["preset"] = o.study.preset;
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s → %s, %d frames, x264 %s; end-to-end PSNR = module images from decoded vs original frames\n",
              capture.rig.name.c_str(), d.name().c_str(), s.frames, o.study.preset.c_str());
  std::printf("%-12s %5s %14s %12s %16s\n", "method", "CRF", "KB per frame", "Mbit/s", "end-to-end dB");
  for (const RateCurve& c : s.curves) {
    for (const RatePoint& p : c.points) {
      std::printf("%-12s %5d %14.1f %12.2f %16.2f\n", c.method.c_str(), p.crf, p.bytes_per_frame / 1e3, p.bitrate_mbps,
                  p.end_to_end_psnr_db);
    }
  }
  std::printf("bitrate of the packed stream at equal end-to-end PSNR (BD-rate): %s against the tiled views, %s "
              "against per-camera streams\n",
              Percent(s.bd_rate_vs_tiled).c_str(), Percent(s.bd_rate_vs_per_camera).c_str());
}

}  // namespace

void AddReduceRdStudyCommand(CLI::App& reduce) {
  auto o = std::make_shared<RdStudyOptions>();
  CLI::App* rd = reduce.add_subcommand(
      "rd-study", "Rate–distortion of the reduced stream against coding every view in full (bitrate saving)");
  rd->add_option("--display", o->display, "Display preset or JSON file")->required();
  rd->add_option("--capture", o->capture, "Capture folder")->required();
  rd->add_option("--frames", o->frames, "Frame range FIRST:LAST (default the first 25)");
  rd->add_option("--crf", o->study.crfs, "x264 CRFs, comma-separated")
      ->delimiter(',')
      ->check(CLI::Range(0, 51))
      ->capture_default_str();
  rd->add_option("--preset", o->study.preset, "x264 speed preset for every stream")
      ->check(CLI::IsMember(X264Presets()))
      ->capture_default_str();
  rd->add_option("--quality-frames", o->study.quality_frames, "Frames converted for each end-to-end PSNR")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  rd->add_option("--pack", o->pack_mode, "Packing of the reduced stream: mask or bbox")
      ->check(CLI::IsMember({"mask", "bbox"}))
      ->capture_default_str();
  rd->add_flag("--rig-matched", o->rig_matched, "Place the rig on the observer line instead of the capture's placement");
  rd->add_option("--picture", o->picture, "Write the rate–distortion plot (.png or .jpg)");
  rd->add_flag("--json", o->json, "Print one JSON object");
  rd->callback([o] {
    if (!o->picture.empty() && !o->picture.ends_with(".png") && !o->picture.ends_with(".jpg")) {
      throw UsageError("--picture: expected a .png or .jpg file name, got \"" + o->picture + "\"");
    }
    RunRdStudy(*o);
  });
}

}  // namespace lfd::cli
