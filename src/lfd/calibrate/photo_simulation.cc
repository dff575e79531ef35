#include "lfd/calibrate/photo_simulation.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "lfd/display/display_geometry.h"
#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {

void PhotoOptions::Check() const {
  LFD_REQUIRE(std::isfinite(gain) && gain > 0 && gain <= 255, "photo: gain {}; expected 0 < gain ≤ 255", gain);
  LFD_REQUIRE(std::isfinite(black_level) && black_level >= 0 && black_level < 128, "photo: black level {}; expected 0…127", black_level);
  LFD_REQUIRE(std::isfinite(vignetting) && vignetting >= 0 && vignetting <= 4, "photo: vignetting {}; expected 0…4", vignetting);
  LFD_REQUIRE(std::isfinite(blur_px) && blur_px >= 0 && blur_px <= 20, "photo: blur {} px; expected 0…20", blur_px);
  LFD_REQUIRE(std::isfinite(noise) && noise >= 0 && noise <= 50, "photo: noise {}; expected 0…50", noise);
}

Camera DefaultCalibrationCamera(const Display& display, int width, int height) {
  Camera c;
  c.name = "calibration camera";
  c.width = width;
  c.height = height;
  const Eigen::Vector3d centre = display.observer();
  const double distance = centre.z();
  // The screen fills 90% of the width or the height, whichever it reaches first.
  const double fx = std::min(0.9 * width / (display.screen_width_mm() / distance), 0.9 * height / (display.screen_height_mm() / distance));
  c.K << fx, 0, width / 2.0, 0, fx, height / 2.0, 0, 0, 1;
  c.distortion = {-0.05, 0, 0, 0, 0, 0, 0, 0};
  // Camera x right, y down, z forward (towards −z of the display): R = diag(1, −1, −1).
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  c.camera_from_world = Rigid3d(Eigen::Quaterniond(r), -r * centre);
  return c;
}

namespace {

float Sample(const cv::Mat& pattern, const Eigen::Vector2d& u) {
  // Pixel i's centre is at i + 0.5.
  const double x = u.x() - 0.5, y = u.y() - 0.5;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double ax = x - x0, ay = y - y0;
  const auto at = [&](int i, int j) {
    i = std::clamp(i, 0, pattern.cols - 1);
    j = std::clamp(j, 0, pattern.rows - 1);
    return static_cast<double>(pattern.at<uint8_t>(j, i));
  };
  return static_cast<float>((1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) + ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1)));
}

}  // namespace

cv::Mat SimulatePhoto(const Display& truth, const Camera& camera, int module, const cv::Mat& pattern, const PhotoOptions& o) {
  o.Check();
  const ModuleProjection& m = truth.module(module);
  LFD_REQUIRE(pattern.type() == CV_8UC1 && pattern.cols == m.width() && pattern.rows == m.height(),
              "photo: the pattern for module {} is {}×{}; expected an 8-bit grey {}×{}", module, pattern.cols, pattern.rows, m.width(),
              m.height());
  const double w = truth.screen_width_mm(), hw = w / 2, hh = truth.screen_height_mm() / 2;
  const int folds = truth.mirrors() ? kMaxMirrorFolds : 0;
  const double cx = camera.K(0, 2), cy = camera.K(1, 2), f = camera.K(0, 0);
  cv::Mat light(camera.height, camera.width, CV_32F);
  ParallelFor(camera.height, 8, [&](int64_t begin, int64_t end, int) {
    for (int64_t y = begin; y < end; ++y) {
      float* row = light.ptr<float>(static_cast<int>(y));
      for (int x = 0; x < camera.width; ++x) {
        const Eigen::Vector2d pixel(x + 0.5, static_cast<double>(y) + 0.5);
        const Ray ray = camera.RayOfPixel(pixel);
        double value = 0;
        if (ray.direction.z() < 0) {
          const double t = -ray.origin.z() / ray.direction.z();
          const Eigen::Vector3d s = ray.origin + t * ray.direction;
          if (std::abs(s.x()) <= hw && std::abs(s.y()) <= hh) {
            for (int fold = -folds; fold <= folds; ++fold) {
              const auto u = m.Project(Eigen::Vector3d(UnfoldX(s.x(), fold, w), s.y(), 0.0));
              if (u && m.InViewport(*u)) value += Sample(pattern, *u);
            }
            // Vignetting: cos⁴ of the angle off the optical axis.
            const double r2 = ((pixel.x() - cx) * (pixel.x() - cx) + (pixel.y() - cy) * (pixel.y() - cy)) / (f * f);
            value *= std::pow(1.0 / (1.0 + r2), 2.0 * o.vignetting);
          }
        }
        row[x] = static_cast<float>(o.black_level + o.gain * value / 255.0);
      }
    }
  });
  if (o.blur_px > 0) cv::GaussianBlur(light, light, cv::Size(0, 0), o.blur_px);
  std::mt19937 rng(o.seed * 7919u + static_cast<uint32_t>(module));
  std::normal_distribution<float> noise(0.0f, static_cast<float>(o.noise));
  cv::Mat photo(light.size(), CV_8UC1);
  for (int y = 0; y < light.rows; ++y) {
    for (int x = 0; x < light.cols; ++x) photo.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(light.at<float>(y, x) + noise(rng));
  }
  return photo;
}

}  // namespace lfd
