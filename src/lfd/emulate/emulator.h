#pragma once
// The display emulator (thesis 2.1, 2.3, DESIGN.md pipeline 5): the image that an eye at Q
// sees on the display, from its module images. For each screen point, the modules (real and
// mirrored) whose emitted ray passes near the eye are blended, each weighted by the screen's
// horizontal angular diffusion kernel of the angle between its ray and the direction to the
// eye; the colour is the normalised weighted sum of those modules' pixels (bilinear) at that
// screen point. Vertically the screen is diffuse: every height sees the same pixels, so the
// view does not change with the eye's height (HPO), and content shows vertical distortion for
// eyes off the observer line's height or distance.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lfd/display/display.h"
#include "lfd/emulate/module_images.h"

namespace lfd {

enum class DiffusionKernel { kGaussian, kTriangle };

struct EmulatorOptions {
  // Output size over the screen rectangle; 0 × 0: the display's 2D-equivalent resolution.
  int width = 0, height = 0;
  // Gaussian (default): a smooth diffuser profile; triangle: linear interpolation between the
  // two nearest modules.
  DiffusionKernel kernel = DiffusionKernel::kGaussian;
  // Kernel width in multiples of the display's angular resolution Φ: the Gaussian's full width
  // at half maximum, or the triangle's half-width. 0: the display's horizontal diffusion
  // (screen.horizontal_diffusion_deg, Φ when not given), i.e. 1.
  double kernel_width = 0.0;

  void Check() const;
};

struct EmulatedView {
  cv::Mat image;              // CV_8UC3 BGR, height × width, over the screen rectangle
  double lit_fraction = 0.0;  // share of pixels that some module lights towards the eye
};

class Emulator {
 public:
  Emulator(const Display& display, const EmulatorOptions& options = {});

  // Throws InputError when the eye is not one CheckEyePosition (display_geometry.h) accepts
  // or the images do not fit the display. Logs a warning when the eye sees less than half of the screen lit (outside
  // the field of view).
  EmulatedView Render(const ModuleImages& images, const Eigen::Vector3d& eye) const;

  int width() const { return width_; }
  int height() const { return height_; }
  // The screen point seen through output pixel centre (i + ½, j + ½).
  Eigen::Vector2d ScreenPoint(double i, double j) const;
  // Kernel weight of an angle (radians) between a module ray and the direction to the eye.
  double Weight(double angle_rad) const;
  double support_rad() const { return support_rad_; }
  // Per module, the framebuffer columns [first, second) the view from `eye` samples (an empty
  // range when none): what a renderer must draw of each module for this one eye. The eye is
  // checked as in Render.
  std::vector<std::pair<int, int>> ModuleColumnsSeen(const Eigen::Vector3d& eye) const;

 private:
  struct Contribution;
  std::vector<std::vector<Contribution>> Columns(const Eigen::Vector3d& eye) const;
  struct VirtualModule {
    double x, z;  // the module centre in its display copy (mirrored per fold)
    int module, fold;
  };
  const Display& display_;
  int width_, height_;
  DiffusionKernel kernel_;
  double width_rad_;    // FWHM or triangle half-width
  double support_rad_;  // beyond this the weight is 0
  std::vector<VirtualModule> virtual_modules_;  // sorted by x
  double mean_z_;
};

}  // namespace lfd
