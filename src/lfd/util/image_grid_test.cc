#include "lfd/util/image_grid.h"

#include <gtest/gtest.h>

#include "lfd/util/error.h"

namespace lfd {
namespace {

TEST(ImageGrid, PlacesImagesRowByRowInBorderedCells) {
  const std::vector<cv::Mat> images = {cv::Mat(2, 3, CV_8UC1, cv::Scalar(10)), cv::Mat(4, 2, CV_8UC1, cv::Scalar(20)),
                                       cv::Mat(1, 1, CV_8UC1, cv::Scalar(30))};
  const cv::Mat grid = ImageGrid(images, 2, 1, cv::Scalar(0));
  // Cells of 3×4 plus a 1-pixel border: two columns, two rows.
  ASSERT_EQ(grid.size(), cv::Size(2 * 5, 2 * 6));
  EXPECT_EQ(grid.at<uint8_t>(1, 1), 10);
  EXPECT_EQ(grid.at<uint8_t>(2, 3), 10);
  EXPECT_EQ(grid.at<uint8_t>(3, 1), 0) << "below the first image: background";
  EXPECT_EQ(grid.at<uint8_t>(4, 6), 20);
  EXPECT_EQ(grid.at<uint8_t>(7, 1), 30);
  EXPECT_EQ(grid.at<uint8_t>(7, 6), 0) << "the empty last cell";
}

TEST(ImageGrid, RefusesWhatItCannotLayOut) {
  EXPECT_THROW(ImageGrid({}, 2), InputError);
  EXPECT_THROW(ImageGrid({cv::Mat(2, 2, CV_8UC1), cv::Mat(2, 2, CV_8UC3)}, 2), InputError);
  EXPECT_THROW(ImageGrid({cv::Mat(2, 2, CV_8UC1)}, 0), InputError);
}

}  // namespace
}  // namespace lfd
