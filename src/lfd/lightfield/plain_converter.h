#pragma once
// Plain light field conversion (thesis 2.7.3, "simple light field rendering"): every module
// pixel blends its two cameras' samples at the ray's screen point. From a conversion table
// (a pure gather) or computing the geometry on the fly; both give identical images.

#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/lightfield/conversion_table.h"

namespace lfd {

// Checks that `cameras` holds one 8-bit BGR image of the right size per rig camera.
void CheckCameraImages(const Rig& rig, const std::vector<cv::Mat>& cameras);

// Module `module`'s image (CV_8UC3, module size) from a table.
cv::Mat ConvertModule(const ConversionTable& table, int module, const std::vector<cv::Mat>& cameras);
// The same into `out`, whose buffer is reused when it already has the module's size (a render
// node converting frame after frame allocates nothing).
void ConvertModule(const ConversionTable& table, int module, const std::vector<cv::Mat>& cameras, cv::Mat* out);
// A planned pixel (GatherPlan): where its footprints start, their fractions and the blend.
struct PlannedPixel {
  uint32_t offset[2];  // byte offset of texel (x0, y0) in each camera image
  uint8_t camera[2];
  uint8_t fraction[2];  // fx | fy << 4
  uint16_t blend;       // camera 0's weight in 1/4096
  uint16_t fast;        // 1: both footprints safely inside (else the entry takes the scalar path)
};
static_assert(sizeof(PlannedPixel) == 16, "planned pixels stay at 16 bytes");

// A table laid out for the gather, 16 bytes per pixel: byte offsets into each camera image and
// packed fractions instead of 1/16-px positions, so a pixel costs no address arithmetic or
// bounds checks. Built once per table and rig (in parallel); the images are the same as
// ConvertModule's. The table must outlive the plan.
class GatherPlan {
 public:
  GatherPlan(const ConversionTable& table, const Rig& rig);
  // InputError unless `cameras` are continuous 8-bit BGR images of the rig's sizes.
  void Convert(int module, const std::vector<cv::Mat>& cameras, cv::Mat* out) const;

 private:
  const ConversionTable* table_;
  std::vector<std::pair<int, int>> camera_sizes_;
  std::vector<std::vector<PlannedPixel>> pixels_;  // per module
};

// The same computed on the fly.
cv::Mat ConvertModuleOnTheFly(const EntryComputer& computer, const Display& display, int module,
                              const std::vector<cv::Mat>& cameras);

// The colour an entry gathers (exposed for the data-reduction code and tests).
void ApplyEntry(const ConversionEntry& e, const std::vector<cv::Mat>& cameras, uint8_t* bgr);

}  // namespace lfd
