#include "lfd/transmit/capture_coding.h"

#include <algorithm>

#include "lfd/transmit/coding_quality.h"
#include "lfd/util/error.h"
#include "lfd/util/progress.h"

namespace lfd {

void PlanCapturePacking(const Display& display, const CaptureFolder& capture, const Sim3d& display_from_world,
                        PackMode mode, CaptureCodingReport* report) {
  report->usage = AnalyzeUsage({&display, &capture.rig, display_from_world});
  LFD_REQUIRE(report->usage.display.ViewsUsed() > 0,
              "{}: display {} reads no pixel of these cameras with this placement (try --rig-matched)",
              capture.folder.string(), display.name());
  report->layout = MakePackLayout(report->usage.display, mode);
}

CaptureCodingReport EncodeCapture(const Display& display, const CaptureFolder& capture,
                                  const Sim3d& display_from_world, PackMode mode, int first, int last,
                                  const H264Options& options, int quality_frames) {
  LFD_REQUIRE(first >= 0 && last <= capture.frames && first < last, "frames {}:{}: the capture has {} frames", first,
              last, capture.frames);
  LFD_REQUIRE(quality_frames >= 0, "quality frames: expected ≥ 0, got {}", quality_frames);
  CaptureCodingReport r;
  PlanCapturePacking(display, capture, display_from_world, mode, &r);
  r.frames = last - first;
  if (quality_frames > 0) r.quality_frames = SpreadFrames(first, last, quality_frames);
  std::vector<cv::Mat> packed;
  std::vector<std::vector<cv::Mat>> sent;  // the cameras of the quality frames
  double jpeg = 0;
  ProgressReporter progress("pack", r.frames);
  CaptureFrameReader reader(capture);
  for (int f = first; f < last; ++f) {
    std::vector<cv::Mat> cameras = reader.Read(f);
    jpeg += static_cast<double>(JpegBytes(cameras));
    packed.push_back(PackFrame(r.layout, r.usage.display, cameras));
    if (std::find(r.quality_frames.begin(), r.quality_frames.end(), f) != r.quality_frames.end()) {
      sent.push_back(std::move(cameras));
    }
    progress.Advance();
  }
  progress.Done();
  r.jpeg_bytes_per_frame = jpeg / r.frames;
  for (const Camera& c : capture.rig.cameras) r.raw_bytes_per_frame_full += 3.0 * c.width * c.height;
  r.raw_bytes_per_frame_packed = 3.0 * r.layout.width * r.layout.height;
  std::vector<cv::Mat> decoded;
  r.coding = EncodeDecodeH264(packed, options, &decoded);

  const cv::Mat used = PackedUsedPixels(r.layout, r.usage.display);
  double psnr_sum = 0;
  for (size_t i = 0; i < packed.size(); ++i) psnr_sum += PsnrFromMse(SumSquaredError(packed[i], decoded[i], used).Mse());
  r.psnr_used_pixels_db = psnr_sum / static_cast<double>(packed.size());
  if (!r.quality_frames.empty()) {
    const EndToEndQuality quality({&display, &capture.rig, display_from_world});
    psnr_sum = 0;
    for (size_t k = 0; k < r.quality_frames.size(); ++k) {
      const std::vector<cv::Mat> received =
          UnpackFrame(r.layout, decoded[static_cast<size_t>(r.quality_frames[k] - first)]);
      psnr_sum += PsnrFromMse(quality.Compare(sent[k], received).Mse());
    }
    r.end_to_end_psnr_db = psnr_sum / static_cast<double>(r.quality_frames.size());
  }
  return r;
}

nlohmann::json CaptureCodingJson(const CaptureCodingReport& r, const Display& display, const Rig& rig) {
  return {{"display", display.name()},
          {"rig", rig.name},
          {"frames", r.frames},
          {"pack", r.layout.mode == PackMode::kMask ? "mask" : "bbox"},
          {"packed_size", {r.layout.width, r.layout.height}},
          {"views_used", r.usage.display.ViewsUsed()},
          {"used_fraction", r.usage.display.UsedFraction()},
          {"raw_bytes_per_frame_full", r.raw_bytes_per_frame_full},
          {"raw_bytes_per_frame_packed", r.raw_bytes_per_frame_packed},
          {"jpeg_bytes_per_frame", r.jpeg_bytes_per_frame},
          {"coded_bytes_per_frame", r.coding.coded_bytes_per_frame},
          {"bitrate_mbps_25fps", r.coding.bitrate_mbps},
          {"psnr_used_pixels_db", r.psnr_used_pixels_db},
          {"end_to_end_psnr_db", r.end_to_end_psnr_db},
          {"end_to_end_frames", r.quality_frames},
          {"psnr_whole_packed_frame_db", r.coding.psnr_whole_frame_db},
          {"encode_fps", r.coding.encode_fps}};
}

}  // namespace lfd
