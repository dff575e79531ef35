#pragma once
// Depth saliency for content-adaptive retargeting (thesis 4.4): which parts of the scene's
// depth range matter. From a few module views of the placed scene (the front end uses the
// central and two lateral modules, thesis 4.5.1): a histogram of the views' depths, each
// pixel weighted by the dilated gradient magnitude of its colour (after Graf et al.: texture
// is where flattening shows), accumulated per depth cluster and weighted by nearness to the
// observer (far objects look flatter anyway).

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/display/display.h"

namespace lfd {

struct SaliencyOptions {
  // Depth clusters over the scene's depth range: the springs of the retargeting problem.
  // 16: the study's sweep (docs/retargeting.md) finds 8 too coarse to follow an object's
  // extent and 32–64 no better while noisier over video.
  int clusters = 16;
  // Steps of the depth histogram, a multiple of clusters (the figures' resolution; each
  // cluster sums its steps).
  int histogram_bins = 256;
  // Colour saliency weight: a pixel counts 1 + colour_weight · |∇I| / mean |∇I| (so 1 gives
  // depth occupancy and texture equal say).
  double colour_weight = 1.0;
  // Steps of the running median that a histogram step must rise above to count (0 or 1:
  // every pixel counts, as the thesis): objects facing the viewer stand out, a ground seen at a
  // slant spreads thinly over every depth and does not. 65 (a quarter of the range): the
  // study (docs/retargeting.md) finds that without it the ground's texture at every depth
  // makes every cluster salient, and adaptive keeps objects no deeper than linear.
  int peak_window = 65;
  // Radius (pixels) of the square dilation of the gradient magnitude, which fills the
  // inside of textured regions (Graf et al.).
  int dilate_radius = 2;
  // Weight each cluster by (d_near / d_i)^p, d the distance from the observer (thesis 4.4: far
  // objects look flatter anyway, so squeezing near clusters shows more). 1: measured on the
  // study's scenes with both display models (docs/retargeting.md): p = 2 (the disparity of a
  // depth interval falls as 1/d²) gives near clusters so much depth that the optical
  // emulator's central view on towers falls below linear's; p = 0 does so on default.
  double nearness_exponent = 1.0;

  // InputError naming the option.
  void Check() const;
};

// One module view of the placed scene: colour (CV_8UC3) and placed-frame depth z (CV_32F, mm;
// non-finite: no surface, ignored).
struct SaliencyView {
  cv::Mat colour;
  cv::Mat depth;
};

struct DepthSaliency {
  double z_far = 0.0, z_near = 0.0;  // the scene's placed depth range, split evenly into clusters
  std::vector<double> histogram;      // histogram_bins shares of the views' surface pixels, far first
  std::vector<double> surface;        // per cluster: share of surface pixels
  std::vector<double> occupancy;      // per cluster: share of surface pixels that count (peak_window)
  std::vector<double> texture;        // per cluster: share of the gradient weight
  std::vector<double> saliency;       // per cluster: the spring stiffness K_i
};

// The modules whose views the front end measures: the central one and two lateral ones a
// third of the row to either side.
std::array<int, 3> SaliencyModules(const Display& display);

// InputError when a view is empty or its colour and depth differ in size. Depths outside
// [z_far, z_near] count in the end clusters.
DepthSaliency MeasureSaliency(const std::vector<SaliencyView>& views, double z_far, double z_near, double observer_z,
                              const SaliencyOptions& options);

}  // namespace lfd
