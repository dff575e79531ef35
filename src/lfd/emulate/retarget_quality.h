#pragma once
// Retargeting judged against the ray tracer (thesis 4.6.1, Table 4.1; docs/retargeting.md):
// a retargeted display's emulated views against the pinhole views of the scene at full depth,
// the display simulated by the s(z) blur model (the thesis' method) and by the optical
// emulator; and how deep each object stays.

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lfd/display/depth_retarget.h"
#include "lfd/display/display.h"
#include "lfd/emulate/metrics.h"
#include "lfd/scene/scene.h"

namespace lfd {

struct RetargetQualityOptions {
  int eyes = 5;          // observer-line eyes for the optical model (the central one is Table 4.1's)
  bool ssim = true;      // SSIM costs about 0.5 s a view
  bool optical = true;   // trace every module and emulate (false: the blur model only)
  void Check() const;
};

// What an ideal window shows: pinhole views of the placed scene (no retargeting) from the
// central observer and the observer-line eyes; `today`: of today's placement (mode none).
struct RetargetReference {
  Eigen::Vector3d centre;
  std::vector<Eigen::Vector3d> eyes;
  std::vector<cv::Mat> placed, today;  // [0]: the centre, then the eyes
};
RetargetReference MakeRetargetReference(const Scene& scene, const Display& display,
                                        const RetargetQualityOptions& options);

struct RetargetQuality {
  ImageMetrics blur_central;            // s(z) blur model, central view
  std::optional<ImageMetrics> optical_central;
  std::vector<ImageMetrics> optical_eyes;
  std::vector<double> object_depth_mm;  // display depth extent of each object (id ≥ 1), by id
  cv::Mat blur_view, optical_view;      // central views
  cv::Mat side_depth;                   // display depth seen from the leftmost eye (CV_32F)
};

// `retarget`: the function (null: today's placement, mode none).
RetargetQuality ScoreRetarget(const Scene& scene, const Display& display, const DepthRetarget* retarget,
                              const RetargetReference& reference, const RetargetQualityOptions& options);

// The display depth extent (mm) of every object with id ≥ 1 at frame 0, indexed by id (0 for
// ids without a mesh): its vertices through the placement and the retargeting (null:
// today's placement).
std::vector<double> ObjectDepthExtents(const Scene& scene, const Display& display, const DepthRetarget* retarget);

}  // namespace lfd
