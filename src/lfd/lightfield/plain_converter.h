#pragma once
// Plain light field conversion (thesis 2.7.3, "simple light field rendering"): every module
// pixel blends its two cameras' samples at the ray's screen point. From a conversion table
// (a pure gather) or computing the geometry on the fly; both give identical images.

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
// The same computed on the fly.
cv::Mat ConvertModuleOnTheFly(const EntryComputer& computer, const Display& display, int module,
                              const std::vector<cv::Mat>& cameras);

// The colour an entry gathers (exposed for the data-reduction code and tests).
void ApplyEntry(const ConversionEntry& e, const std::vector<cv::Mat>& cameras, uint8_t* bgr);

}  // namespace lfd
