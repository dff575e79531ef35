#include "lfd/cluster/window_presenter.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"

namespace lfd {
namespace {

// Under an X server (ctest runs this under xvfb-run): the window shows the modules side by
// side, pixel for pixel, frame after frame.
TEST(WindowPresenter, TheWindowShowsTheModulesSideBySideExactly) {
  if (!WindowsAvailable()) GTEST_SKIP() << "no X display (cluster/WindowUnderXvfb runs this under xvfb-run)";
  WindowOptions o;
  o.read_back = true;
  WindowPresenter window(o);
  cv::RNG rng(3);
  for (int frame = 0; frame < 3; ++frame) {
    std::vector<cv::Mat> modules;
    for (int k = 0; k < 3; ++k) {
      cv::Mat m(48, 64, CV_8UC3);
      rng.fill(m, cv::RNG::UNIFORM, 0, 256);
      modules.push_back(m);
    }
    FrameMessage message;
    message.frame_id = static_cast<uint64_t>(frame);
    window.Present(message, 6, modules);
    const cv::Mat shown = window.ReadBack();
    ASSERT_EQ(shown.size(), cv::Size(3 * 64, 48));
    cv::Mat expected;
    cv::hconcat(modules, expected);
    EXPECT_EQ(cv::norm(shown, expected, cv::NORM_INF), 0.0) << "frame " << frame;
  }
  EXPECT_FALSE(window.closed());
  std::vector<cv::Mat> wrong = {cv::Mat(48, 64, CV_8UC3)};
  EXPECT_THROW(window.Present(FrameMessage{}, 6, wrong), InputError);
}

TEST(WindowPresenter, NoDisplayIsNamed) {
  if (WindowsAvailable()) GTEST_SKIP() << "a display is there";
  try {
    WindowPresenter window;
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("xvfb-run"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lfd
