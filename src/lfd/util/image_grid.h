#pragma once
// Pictures made of pictures (mask sheets, side-by-side comparisons): images laid out in a grid.

#include <vector>

#include <opencv2/core.hpp>

namespace lfd {

// Lays `images` (all of one type) out row by row, `columns` per row, each in a cell the size
// of the largest image (top-left aligned) with `border` pixels of `background` around every
// cell. InputError when the list is empty, the types differ or columns < 1.
cv::Mat ImageGrid(const std::vector<cv::Mat>& images, int columns, int border = 4,
                  const cv::Scalar& background = cv::Scalar::all(128));

}  // namespace lfd
