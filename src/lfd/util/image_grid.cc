#include "lfd/util/image_grid.h"

#include <algorithm>

#include "lfd/util/error.h"

namespace lfd {

cv::Mat ImageGrid(const std::vector<cv::Mat>& images, int columns, int border, const cv::Scalar& background) {
  LFD_REQUIRE(!images.empty(), "image grid: no images");
  LFD_REQUIRE(columns >= 1 && border >= 0, "image grid: expected columns ≥ 1 and border ≥ 0, got {} and {}", columns,
              border);
  int cell_w = 0, cell_h = 0;
  for (const cv::Mat& m : images) {
    LFD_REQUIRE(!m.empty() && m.type() == images.front().type(), "image grid: images differ in type or are empty");
    cell_w = std::max(cell_w, m.cols);
    cell_h = std::max(cell_h, m.rows);
  }
  const int cols = std::min<int>(columns, static_cast<int>(images.size()));
  const int rows = (static_cast<int>(images.size()) + columns - 1) / columns;
  const int pitch_x = cell_w + 2 * border, pitch_y = cell_h + 2 * border;
  cv::Mat grid(rows * pitch_y, cols * pitch_x, images.front().type(), background);
  for (size_t i = 0; i < images.size(); ++i) {
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    images[i].copyTo(grid(cv::Rect(c * pitch_x + border, r * pitch_y + border, images[i].cols, images[i].rows)));
  }
  return grid;
}

}  // namespace lfd
