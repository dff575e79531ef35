#pragma once
// The sweep on a camera's own pixel rays, matched against the other cameras (depth_sweep.h):
// depth for real multiview data with ground truth, such as the HCI 4D light field benchmark's
// rows of parallel cameras (../shared/data/hci), where depth is given as disparity.

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/lightfield/depth_sweep.h"

namespace lfd {

// A camera's pixel rays: level-0 position (x, y) is the pixel position (centres at +½).
class CameraPixelRays : public SweepRays {
 public:
  explicit CameraPixelRays(const Camera& camera) : camera_(camera) {}
  int width() const override { return camera_.width; }
  int height() const override { return camera_.height; }
  bool RayAt(double x, double y, Ray* ray) const override;

 private:
  const Camera& camera_;
};

// A row of parallel cameras (R = I, centres k·baseline along x) whose principal points are
// shifted so that a point at disparity d in the reference camera's pixel x appears at
// x − d·(k − k_ref) in camera k (the HCI convention). Depth value = disparity (pixels);
// Z = f·baseline / (d + shift). Affine in homogeneous coordinates, so the sweep's scene rays
// are straight.
class DisparityDepthToScene : public DepthToScene {
 public:
  DisparityDepthToScene(double focal_px, double baseline, double shift_px)
      : fb_(focal_px * baseline), shift_(shift_px) {}
  Eigen::Vector4d ScenePoint(const Ray& ray, double disparity) const override;
  bool AffineInDepth() const override { return true; }
  double focal_times_baseline() const { return fb_; }
  double shift_px() const { return shift_; }

 private:
  double fb_, shift_;
};

// One HCI benchmark scene: the middle row of its 9×9 grid, input_Cam036.png … input_Cam044.png,
// and the centre view's ground-truth disparity gt_disp_lowres.pfm (flipped to top-down).
struct HciRow {
  Rig rig;                      // cameras in file order, the centre one (Cam040) is index 4
  std::vector<cv::Mat> images;  // 8-bit BGR
  cv::Mat truth;                // CV_32F disparity of the centre view
  DisparityDepthToScene mapping{1000.0, 1.0, 10.0};
  int centre = 4;
};
// InputError naming the file when one is missing or of the wrong size.
HciRow LoadHciRow(const std::filesystem::path& folder);

// The HCI rows' disparity range swept (the benchmark's scenes lie within −3.2 … 2.7 px).
constexpr double kHciDisparityMin = -3.5, kHciDisparityMax = 3.5;
// Sweep options for these rows' sub-pixel disparities: `levels` levels (coarser ones lose the
// fine structure here), searched down to full resolution, 256 planes, eight cameras, 3×3 median.
DepthSweepOptions HciSweepOptions(int levels);
// The disparity of every pixel of the centre view, matched against the other cameras.
cv::Mat SweepHciCentre(const HciRow& row, const DepthSweepOptions& options);

}  // namespace lfd
