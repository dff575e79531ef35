#pragma once
// What a transmission costs in quality, measured where it matters (thesis 3.7): not over the
// whole packed frame — whose zeroed unused pixels and padding code almost free and perfectly,
// inflating its PSNR — but (a) over the pixels of the packed frame that the display reads and
// (b) end to end: the module images the render nodes convert from the decoded frames against
// the module images converted from the original capture.

#include <vector>

#include <opencv2/core.hpp>

#include "lfd/lightfield/conversion_table.h"
#include "lfd/transmit/frame_packing.h"
#include "lfd/transmit/usage_masks.h"
#include "lfd/util/psnr.h"

namespace lfd {

// 255 where the packed raw 3D frame holds a pixel the display reads, 0 elsewhere (unused
// pixels of a region, gaps, padding). The same for both pack modes.
cv::Mat PackedUsedPixels(const PackLayout& layout, const UsageMasks& masks);

// End-to-end quality: converts camera images to every module of the display with one
// conversion table (built once, for the whole display) and compares, over the module pixels
// that read a camera.
class EndToEndQuality {
 public:
  explicit EndToEndQuality(const ConversionGeometry& geometry);
  // Squared error of the module images converted from `received` against those converted
  // from `sent` (both: one image per camera of the rig), summed over the display.
  SquaredError Compare(const std::vector<cv::Mat>& sent, const std::vector<cv::Mat>& received) const;
  size_t table_bytes() const { return table_.bytes(); }

 private:
  ConversionTable table_;
  std::vector<double> read_pixels_;  // per module: pixels whose entry reads a camera
};

// `count` frame indices spread evenly over [first, last), the first frame always among them.
std::vector<int> SpreadFrames(int first, int last, int count);

}  // namespace lfd
