// lfd reduce encode: pack the used camera pixels of a capture into raw 3D frames, H.264-code
// them and report sizes, bitrate and quality (thesis 3.6–3.7).
#include <cstdio>
#include <memory>

#include "lfd/cli/commands.h"
#include "lfd/cli/reduce_commands.h"
#include "lfd/display/display_json.h"
#include "lfd/transmit/capture_coding.h"
#include "lfd/transmit/video_coding.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {

struct EncodeOptions {
  std::string display, capture;
  std::string pack_mode = "mask";
  std::string frames;  // FIRST:LAST, default all
  std::string x264_preset = "veryfast";
  int crf = 23;
  int bitrate_kbps = 0;  // > 0: average bitrate instead of CRF
  int quality_frames = 5;  // frames converted to every module for the end-to-end PSNR
  bool rig_matched = false;
  bool json = false;
};

void RunEncode(const EncodeOptions& o) {
  ScopedTimer timer("reduce encode");
  const Display d = LoadDisplay(o.display);
  const CaptureFolder capture = OpenCapture(o.capture);
  auto [first, last] = std::pair<int, int>(0, capture.frames);
  if (!o.frames.empty()) std::tie(first, last) = ParseRange("--frames", o.frames);
  H264Options h264;
  h264.crf = o.crf;
  h264.bitrate_kbps = o.bitrate_kbps;
  h264.preset = o.x264_preset;
  const CaptureCodingReport report = EncodeCapture(d, capture, CapturePlacement(d, capture, o.rig_matched),
                                                   ParsePackMode(o.pack_mode), first, last, h264, o.quality_frames);
  const CodingReport& r = report.coding;
  const PackLayout& layout = report.layout;
  nlohmann::json j = CaptureCodingJson(report, d, capture.rig);
  j["crf"] = o.bitrate_kbps > 0 ? nlohmann::json() : nlohmann::json(o.crf);
  j["preset"] = o.x264_preset;
  j["layout"] = layout.ToJson();
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s → %s, %d frames, %s packing\n", capture.rig.name.c_str(), d.name().c_str(), report.frames,
              o.pack_mode.c_str());
  std::printf("  camera pixels used        %.1f%% (%d views)\n", 100 * report.usage.display.UsedFraction(),
              report.usage.display.ViewsUsed());
  std::printf("  raw multiview frame       %.2f MB (packed: %.2f MB, %d×%d)\n", report.raw_bytes_per_frame_full / 1e6,
              report.raw_bytes_per_frame_packed / 1e6, layout.width, layout.height);
  std::printf("  JPEG multiview frame      %.3f MB (all cameras, quality 90)\n", report.jpeg_bytes_per_frame / 1e6);
  std::printf("  H.264 coded frame         %.1f KB, %.2f Mbit/s at 25 fps, %.0f frames/s encoded\n",
              r.coded_bytes_per_frame / 1e3, r.bitrate_mbps, r.encode_fps);
  std::printf("  PSNR, used pixels         %.2f dB (the packed frame's pixels the display reads)\n",
              report.psnr_used_pixels_db);
  if (!report.quality_frames.empty()) {
    std::printf("  PSNR, end to end          %.2f dB (module images from decoded vs original frames, %zu frames)\n",
                report.end_to_end_psnr_db, report.quality_frames.size());
  }
  std::printf("  PSNR, whole packed frame  %.2f dB (zeroed unused pixels and padding included)\n",
              r.psnr_whole_frame_db);
}

}  // namespace

void AddReduceEncodeCommand(CLI::App& reduce) {
  auto o = std::make_shared<EncodeOptions>();
  CLI::App* encode = reduce.add_subcommand(
      "encode", "Pack the used camera pixels of a capture into raw 3D frames, H.264-code them and report");
  encode->add_option("--display", o->display, "Display preset or JSON file")->required();
  encode->add_option("--capture", o->capture, "Capture folder")->required();
  encode->add_option("--pack", o->pack_mode, "mask: unread pixels replaced by the nearest read one; bbox: whole bounding boxes")
      ->check(CLI::IsMember({"mask", "bbox"}))
      ->capture_default_str();
  encode->add_option("--frames", o->frames, "Frame range FIRST:LAST (default all)");
  encode->add_option("--crf", o->crf, "x264 constant rate factor")->check(CLI::Range(0, 51))->capture_default_str();
  encode->add_option("--bitrate", o->bitrate_kbps, "Average bitrate in kbit/s instead of CRF")->check(CLI::NonNegativeNumber);
  encode->add_option("--preset", o->x264_preset, "x264 speed preset (ultrafast … veryslow)")
      ->check(CLI::IsMember(X264Presets()))
      ->capture_default_str();
  encode->add_option("--quality-frames", o->quality_frames,
                     "Frames (spread over the range) converted to every module from the original and the decoded "
                     "frames for the end-to-end PSNR; 0 skips it")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  encode->add_flag("--rig-matched", o->rig_matched, "Place the rig on the observer line instead of the capture's placement");
  encode->add_flag("--json", o->json, "Print one JSON object");
  encode->callback([o] { RunEncode(*o); });
}

}  // namespace lfd::cli
