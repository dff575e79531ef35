#pragma once
// The depth range of what the cameras see (issue 27: "the swept range comes from the scene,
// not the display"): a coarse sweep of a few cameras' own pixel rays against their neighbours
// over a wide range in inverse depth, the range of the depths that matched well.
//
// A display's comfortable range (±500 mm on lfd72) is where it shows depth sharply, not where
// the scene is: a backdrop metres behind the screen, swept only to −500 mm, takes the range's
// end and the colour of the wrong camera pixels. Sweeping to where the scene ends gives it
// its own colour; the display then shows it as blurred as its depth of field makes it.

#include <vector>

#include <opencv2/core.hpp>

#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/depth_sweep.h"

namespace lfd {

struct SceneDepthRangeOptions {
  // Pixel step of the cameras' sampled rays (8: 80×60 rays of a VGA camera).
  int pixel_step = 8;
  // Cameras swept: spread evenly over the rig (the others are matched against).
  int cameras = 3;
  // Planes of the wide sweep, evenly in inverse depth from half way between the screen and the
  // cameras to `far_factor` times the cameras' distance behind them.
  int planes = 64;
  double far_factor = 10.0;
  // The fraction of matched rays ignored at either end of the range (outliers). Rays whose
  // best plane is at either end of the wide range are never counted.
  double tail = 0.01;
  // Rays whose matching cost exceeds this fraction of the cost's maximum (α + β) are ignored
  // (occluded, specular, or seen by one camera only).
  double max_cost = 0.5;
  // Rays whose second cost minimum is within this of the best are ignored: the costs cannot
  // tell their depth (untextured areas pick the range's end, repetitive ones a period off).
  double min_margin = 0.05;
  // Content beyond the given range widens it only where at least this share of the sampled
  // rays match there: a backdrop covers an area, a line of false matches does not.
  double min_share = 0.05;

  void Check() const;
};

struct SceneDepthRange {
  double depth_min = 0, depth_max = 0;  // display z (mm), far and near end
  int rays = 0;                          // rays that matched well (the range is theirs)
};

// The display-space depth range (z, mm) of the scene that `pyramids` show, for cameras
// standing in front of the screen; an end beyond [within_min, within_max] (the comfortable
// range) only where enough rays match there (`min_share`). nullopt when too few rays matched
// (fewer than 100) or a camera stands behind the screen.
std::optional<SceneDepthRange> EstimateSceneDepthRange(const ConversionGeometry& geometry,
                                                       const CameraPyramids& pyramids, double within_min,
                                                       double within_max, const SceneDepthRangeOptions& options = {});

// The rig's mean camera z in the display frame: the origin of the sweep's inverse-depth
// spacing (PlaneSpacing).
double MeanCameraDisplayZ(const ConversionGeometry& geometry);

}  // namespace lfd
