#pragma once
// The whole transmission path for a capture (thesis 3.6): usage masks for the display, raw 3D
// frames packed from every frame's used pixels, H.264 coded and decoded, beside the "before"
// figures (full frames raw and as JPEG).

#include <nlohmann/json.hpp>

#include "lfd/lightfield/capture_frames.h"
#include "lfd/transmit/frame_packing.h"
#include "lfd/transmit/usage_masks.h"
#include "lfd/transmit/video_coding.h"

namespace lfd {

struct CaptureCodingReport {
  UsageAnalysis usage;
  PackLayout layout;
  int frames = 0;
  double raw_bytes_per_frame_full = 0;    // every camera's full frame, 3 bytes per pixel
  double raw_bytes_per_frame_packed = 0;  // the packed raw 3D frame
  double jpeg_bytes_per_frame = 0;        // every camera's full frame as JPEG (quality 90)
  CodingReport coding;                    // its psnr_whole_frame_db counts zeros and padding
  // PSNR of the decoded packed frames over the pixels the display reads (coding_quality.h),
  // mean over all frames.
  double psnr_used_pixels_db = 0;
  // PSNR of the module images converted from the decoded frames against those converted from
  // the original capture, over the module pixels that read a camera, mean over
  // `quality_frames` frames spread over the range (0: not measured).
  double end_to_end_psnr_db = 0;
  std::vector<int> quality_frames;
};

// The usage and packing plan for a capture placed in `display` by `display_from_world`.
// InputError when the display reads none of the cameras' pixels.
void PlanCapturePacking(const Display& display, const CaptureFolder& capture, const Sim3d& display_from_world,
                        PackMode mode, CaptureCodingReport* report);

// Packs frames [first, last) of `capture`, codes and decodes them, and measures the quality of
// what was received; the end-to-end figure converts `quality_frames` of them (spread over the
// range; 0 skips it) to every module, from the original and from the decoded frames.
CaptureCodingReport EncodeCapture(const Display& display, const CaptureFolder& capture,
                                  const Sim3d& display_from_world, PackMode mode, int first, int last,
                                  const H264Options& options, int quality_frames = 5);

// What `lfd reduce encode --json` prints (keys in docs/cli.md), without the layout.
nlohmann::json CaptureCodingJson(const CaptureCodingReport& report, const Display& display, const Rig& rig);

}  // namespace lfd
