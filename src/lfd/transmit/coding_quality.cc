#include "lfd/transmit/coding_quality.h"

#include <algorithm>

#include "lfd/lightfield/plain_converter.h"
#include "lfd/util/error.h"

namespace lfd {

cv::Mat PackedUsedPixels(const PackLayout& layout, const UsageMasks& masks) {
  LFD_REQUIRE(masks.masks.size() == layout.cameras.size(), "packed mask: {} masks for a layout of {} cameras",
              masks.masks.size(), layout.cameras.size());
  cv::Mat used(layout.height, layout.width, CV_8UC1, cv::Scalar(0));
  for (const PackLayout::Region& r : layout.regions) {
    cv::Mat transposed;
    cv::transpose(masks.masks[static_cast<size_t>(r.camera)](r.box), transposed);
    transposed.copyTo(used(r.packed_rect()));
  }
  return used;
}

EndToEndQuality::EndToEndQuality(const ConversionGeometry& geometry)
    : table_(ConversionTable::Build(geometry, 0, geometry.display->num_modules())) {
  // Module pixels that read no camera are black in both images compared: they add nothing to
  // the sum and are left out of the count, counted once here rather than per comparison.
  for (int m = table_.first_module(); m < table_.last_module(); ++m) {
    double read = 0;
    for (const ConversionEntry& e : table_.entries(m)) read += e.empty() ? 0 : 1;
    read_pixels_.push_back(read);
  }
}

SquaredError EndToEndQuality::Compare(const std::vector<cv::Mat>& sent, const std::vector<cv::Mat>& received) const {
  SquaredError total;
  cv::Mat a, b;  // reused across modules
  for (int m = table_.first_module(); m < table_.last_module(); ++m) {
    ConvertModule(table_, m, sent, &a);
    ConvertModule(table_, m, received, &b);
    SquaredError e = SumSquaredError(a, b);
    e.count = read_pixels_[static_cast<size_t>(m - table_.first_module())] * 3;
    total += e;
  }
  return total;
}

std::vector<int> SpreadFrames(int first, int last, int count) {
  LFD_REQUIRE(first < last && count >= 1, "frames {}:{}, {} to pick: expected a non-empty range", first, last, count);
  const int n = std::min(count, last - first);
  std::vector<int> frames;
  for (int i = 0; i < n; ++i) frames.push_back(first + static_cast<int>((static_cast<int64_t>(i) * (last - first)) / n));
  return frames;
}

}  // namespace lfd
