#include "lfd/display/display_plot.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "lfd/display/display_json.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

int CountColour(const cv::Mat& image, const cv::Vec3b& colour, int tolerance) {
  int n = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - colour[0]) <= tolerance && std::abs(p[1] - colour[1]) <= tolerance &&
          std::abs(p[2] - colour[2]) <= tolerance) {
        ++n;
      }
    }
  }
  return n;
}

TEST(DisplayPlot, DrawsScreenModulesMirrorsAndRays) {
  const Display display = LoadDisplayPreset("lfd72");
  const cv::Mat image = RenderDisplayPlot(display);
  ASSERT_EQ(image.cols, 1600);
  EXPECT_GT(image.rows, 300);
  EXPECT_GT(CountColour(image, {200, 90, 20}, 10), 72 * 10) << "module dots";
  EXPECT_GT(CountColour(image, {0, 140, 255}, 10), 500) << "light rays";
  EXPECT_GT(CountColour(image, {190, 160, 120}, 3), 200) << "mirrors";

  DisplayDescription d = display.spec();
  d.mirrors = false;
  d.generated.reset();
  const cv::Mat without = RenderDisplayPlot(Display(d));
  EXPECT_LT(CountColour(without, {190, 160, 120}, 3), 20) << "no mirrors drawn";
}

TEST(DisplayPlot, WritesAReadablePng) {
  const auto file = std::filesystem::temp_directory_path() / "lfd_plot_test" / "desk.png";
  std::filesystem::remove_all(file.parent_path());
  WriteDisplayPlot(LoadDisplayPreset("desk"), file, DisplayPlotOptions{.width_px = 800});
  const cv::Mat back = cv::imread(file.string());
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, 800);
  std::filesystem::remove_all(file.parent_path());
  EXPECT_THROW(DisplayPlotOptions{.width_px = 10}.Check(), InputError);
}

}  // namespace
}  // namespace lfd
