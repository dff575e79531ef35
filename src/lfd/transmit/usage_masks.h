#pragma once
// Display-aware data reduction (thesis 3.5–3.6): the conversion geometry is static, so which
// camera pixels the display ever reads is known before capture. Usage masks mark every camera
// pixel that any module pixel reads (its whole bilinear footprint), for the whole display and
// for each render node.

#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "lfd/lightfield/conversion_table.h"

namespace lfd {

struct UsageMasks {
  std::vector<cv::Mat> masks;  // per camera, CV_8U, 255 where read

  int ViewsUsed() const;                     // cameras with any pixel read
  double UsedFraction() const;               // read pixels / all camera pixels
  std::vector<double> CameraFractions() const;
  std::vector<cv::Rect> BoundingBoxes() const;  // empty rect for unused cameras
  void Merge(const UsageMasks& other);          // OR
};

// Masks of modules [first, last), computing each pixel's entry on the fly (no table held).
UsageMasks ComputeUsageMasks(const EntryComputer& computer, const Display& display, const Rig& rig, int first,
                             int last);

struct UsageAnalysis {
  UsageMasks display;               // the whole display
  std::vector<UsageMasks> per_node;
};
UsageAnalysis AnalyzeUsage(const ConversionGeometry& geometry);
// JSON: views_used, used_fraction, per_camera, per_node [{node, modules, views_used, used_fraction}],
// mean_views_per_node, mean_used_fraction_per_node.
nlohmann::json UsageJson(const UsageAnalysis& analysis, const Display& display, const Rig& rig);

// Placement of a rig's world for analysis when no scene fixes it: the scene centre (the rig's
// region of interest, or its origin) on the screen centre, scaled so the rig's distance from it
// (RigDistance) equals the observer distance — the cameras stand where the viewers do (thesis
// Figure 2.9).
Sim3d RigMatchedDisplayFromWorld(const Rig& rig, const Display& display);

}  // namespace lfd
