#include "lfd/transmit/capture_coding.h"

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
                                  const H264Options& options) {
  LFD_REQUIRE(first >= 0 && last <= capture.frames && first < last, "frames {}:{}: the capture has {} frames", first,
              last, capture.frames);
  CaptureCodingReport r;
  PlanCapturePacking(display, capture, display_from_world, mode, &r);
  r.frames = last - first;
  std::vector<cv::Mat> packed;
  double jpeg = 0;
  ProgressReporter progress("pack", r.frames);
  CaptureFrameReader reader(capture);
  for (int f = first; f < last; ++f) {
    const std::vector<cv::Mat> cameras = reader.Read(f);
    jpeg += static_cast<double>(JpegBytes(cameras));
    packed.push_back(PackFrame(r.layout, r.usage.display, cameras));
    progress.Advance();
  }
  progress.Done();
  r.jpeg_bytes_per_frame = jpeg / r.frames;
  for (const Camera& c : capture.rig.cameras) r.raw_bytes_per_frame_full += 3.0 * c.width * c.height;
  r.raw_bytes_per_frame_packed = 3.0 * r.layout.width * r.layout.height;
  r.coding = EncodeDecodeH264(packed, options);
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
          {"psnr_db", r.coding.psnr_db},
          {"encode_fps", r.coding.encode_fps}};
}

}  // namespace lfd
