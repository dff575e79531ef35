#include "lfd/capture/camera.h"

#include <gtest/gtest.h>

#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "lfd/capture/rig.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

Camera DistortedCamera() {
  Camera cam;
  cam.width = 960;
  cam.height = 720;
  cam.K << 800, 0.5, 481.2, 0, 805, 359.1, 0, 0, 1;
  cam.distortion = {-0.21, 0.07, 0.001, -0.0015, -0.01, 0.0, 0.0, 0.0};
  cam.camera_from_world = LookAt(Eigen::Vector3d(0.3, 0.1, 2.0), Eigen::Vector3d(0, 0, 0));
  return cam;
}

TEST(Camera, ProjectUnprojectRoundTripWithDistortion) {
  const Camera cam = DistortedCamera();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d pixel(u(rng) * cam.width, u(rng) * cam.height);
    const double depth = 0.5 + 5.0 * u(rng);
    const Eigen::Vector3d p = cam.Unproject(pixel, depth);
    const auto back = cam.Project(p);
    ASSERT_TRUE(back.has_value());
    EXPECT_LT((*back - pixel).norm(), 1e-8) << "pixel " << pixel.transpose() << " depth " << depth;
    EXPECT_NEAR((cam.camera_from_world * p).z(), depth, 1e-12);
    // The pixel's ray passes through the point.
    const Ray ray = cam.RayOfPixel(pixel);
    const Eigen::Vector3d q = p - ray.origin;
    EXPECT_LT((q - q.dot(ray.direction) * ray.direction).norm(), 1e-9);
  }
}

TEST(Camera, ProjectionAgreesWithOpenCv) {
  // OpenCV's projectPoints is the reference for the distortion model; lfd's principal point
  // is OpenCV's + 0.5 px. projectPoints ignores skew, so compare without it.
  Camera cam = DistortedCamera();
  cam.K(0, 1) = 0.0;
  std::vector<cv::Point3d> points;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  for (int i = 0; i < 200; ++i) points.emplace_back(u(rng), u(rng), u(rng) * 0.5);
  cv::Mat k_cv, r_cv, rvec;
  Eigen::Matrix3d k = cam.K;
  k(0, 2) -= 0.5;
  k(1, 2) -= 0.5;
  cv::eigen2cv(k, k_cv);
  cv::eigen2cv(Eigen::Matrix3d(cam.camera_from_world.rotation.toRotationMatrix()), r_cv);
  cv::Rodrigues(r_cv, rvec);
  const Eigen::Vector3d& t = cam.camera_from_world.translation;
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  const cv::Mat dist(1, 8, CV_64F, const_cast<double*>(cam.distortion.data()));
  std::vector<cv::Point2d> projected;
  cv::projectPoints(points, rvec, tvec, k_cv, dist, projected);
  for (size_t i = 0; i < points.size(); ++i) {
    const auto ours = cam.Project(Eigen::Vector3d(points[i].x, points[i].y, points[i].z));
    ASSERT_TRUE(ours.has_value());
    EXPECT_NEAR(ours->x(), projected[i].x + 0.5, 1e-6);
    EXPECT_NEAR(ours->y(), projected[i].y + 0.5, 1e-6);
  }
}

TEST(Camera, BehindTheCameraDoesNotProject) {
  const Camera cam = DistortedCamera();
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(0.6, 0.2, 4.0)).has_value());
}

TEST(Camera, CheckRejectsBadIntrinsics) {
  Camera cam = DistortedCamera();
  cam.K(0, 0) = -1;
  EXPECT_THROW(cam.Check("cam"), InputError);
  cam = DistortedCamera();
  cam.width = 0;
  EXPECT_THROW(cam.Check("cam"), InputError);
  cam = DistortedCamera();
  cam.distortion[0] = std::nan("");
  EXPECT_THROW(cam.Check("cam"), InputError);
}

}  // namespace
}  // namespace lfd
