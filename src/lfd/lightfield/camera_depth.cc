#include "lfd/lightfield/camera_depth.h"

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "lfd/util/error.h"
#include "lfd/util/image_io.h"

namespace lfd {

bool CameraPixelRays::RayAt(double x, double y, Ray* ray) const {
  *ray = camera_.RayOfPixel(Eigen::Vector2d(x, y));
  return true;
}

Eigen::Vector4d DisparityDepthToScene::ScenePoint(const Ray& ray, double disparity) const {
  // Point at camera depth Z = fb / (d + shift) on the ray (the ray's z is the camera's z):
  // homogeneous (origin·w + direction/dir_z, w) with w = 1/Z, affine in d.
  const double w = (disparity + shift_) / fb_;
  const Eigen::Vector3d p = ray.origin * w + ray.direction / ray.direction.z();
  return {p.x(), p.y(), p.z(), w};
}

HciRow LoadHciRow(const std::filesystem::path& folder) {
  HciRow row;
  row.rig.name = "hci";
  row.rig.unit = "m";
  const double f = row.mapping.focal_times_baseline();  // baseline 1: focal = fb
  const double shift = row.mapping.shift_px();
  for (int k = -4; k <= 4; ++k) {
    const std::filesystem::path file = folder / fmt::format("input_Cam{:03d}.png", 40 + k);
    cv::Mat image = ReadImage(file, cv::IMREAD_COLOR);
    LFD_REQUIRE(image.cols == 512 && image.rows == 512, "{}: {}×{}, expected the benchmark's 512×512", file.string(),
                image.cols, image.rows);
    Camera c;
    c.name = fmt::format("cam{:03d}", 40 + k);
    c.width = image.cols;
    c.height = image.rows;
    // x_k = f·(X − k)/Z + c_x + k·shift: disparity d = f/Z − shift moves a point by −d·k.
    c.K << f, 0, image.cols / 2.0 + k * shift, 0, f, image.rows / 2.0, 0, 0, 1;
    c.camera_from_world.translation = Eigen::Vector3d(-k, 0, 0);
    row.rig.cameras.push_back(c);
    row.images.push_back(image);
  }
  const std::filesystem::path gt = folder / "gt_disp_lowres.pfm";
  cv::Mat truth = ReadImage(gt, cv::IMREAD_UNCHANGED);
  LFD_REQUIRE(truth.type() == CV_32F && truth.cols == 512 && truth.rows == 512,
              "{}: expected a 512×512 single-channel float disparity", gt.string());
  row.truth = truth;
  return row;
}

DepthSweepOptions HciSweepOptions(int levels) {
  DepthSweepOptions o;
  o.levels = levels;
  o.finest_level = 0;
  o.median_size = 3;
  o.planes = 256;
  o.cameras = DepthSweepPlan::kMaxCameras;
  return o;
}

cv::Mat SweepHciCentre(const HciRow& row, const DepthSweepOptions& options) {
  const CameraPixelRays rays(row.rig.cameras[static_cast<size_t>(row.centre)]);
  const DepthSweepPlan plan(rays, row.mapping, row.rig, kHciDisparityMin, kHciDisparityMax, options);
  CameraPyramids pyramids;
  pyramids.Build(row.rig, row.images, options);
  DepthSweepResult r;
  plan.Sweep(pyramids, &r);
  return r.depth;
}

}  // namespace lfd
