#include "lfd/interact/interactive_view.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "lfd/emulate/seen_modules.h"
#include "lfd/scene/mesh_builders.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/util/error.h"

namespace lfd {

Scene TilesScene(const TouchTrial& trial) {
  LFD_REQUIRE(trial.target >= 0 && trial.target < 3, "touch trial: target {} must be 0, 1 or 2", trial.target);
  LFD_REQUIRE(std::isfinite(trial.tile_mm) && trial.tile_mm > 0, "touch trial: tile_mm {} must be > 0", trial.tile_mm);
  Scene scene;
  scene.name = "tiles";
  scene.background = Eigen::Vector3f(0.08f, 0.08f, 0.1f);
  const double m = 1e-3;  // the scene is in metres, placed 1000 mm to the metre
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& c = trial.tiles[static_cast<size_t>(k)];
    LFD_REQUIRE(c.allFinite(), "touch trial: tile {} centre is not finite", k);
    Mesh tile = MakeBox(k == trial.target ? "target" : "tile " + std::to_string(k), m * c,
                        m * Eigen::Vector3d(trial.tile_mm, trial.tile_mm, TouchTrial::kThicknessMm));
    tile.object_id = k + 1;
    tile.colour = k == trial.target ? Eigen::Vector3f(0.9f, 0.12f, 0.1f) : Eigen::Vector3f(0.7f, 0.7f, 0.72f);
    scene.meshes.push_back(std::move(tile));
  }
  scene.display_from_world = Sim3d(1000.0, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  scene.roi.extents = Eigen::Vector3d(0.4, 0.25, 0.15);
  return scene;
}

Sim3d PosedDisplayFromWorld(const Sim3d& display_from_world, const ObjectPose& pose) {
  return Sim3d(pose.scale, pose.orientation.normalized(), pose.position) * display_from_world;
}

Affine34 DefaultDisplayFromLeap(const Display& display) {
  Affine34 a = Affine34::Zero();
  a.leftCols<3>().setIdentity();
  a.col(3) = Eigen::Vector3d(0, -200, display.comfortable_front_mm() / 2);
  return a;
}

std::optional<Eigen::Vector2d> ViewPixelOf(const Display& display, const Emulator& emulator, const Eigen::Vector3d& eye,
                                           const Eigen::Vector3d& p) {
  if (!p.allFinite() || !(p.z() < eye.z())) return std::nullopt;
  const Eigen::Vector3d s = eye + (p - eye) * (eye.z() / (eye.z() - p.z()));  // on the screen plane
  const double w = display.screen_width_mm(), h = display.screen_height_mm();
  return Eigen::Vector2d((s.x() + w / 2) / w * emulator.width(), (h / 2 - s.y()) / h * emulator.height());
}

void DrawOverlay(cv::Mat& view, const std::optional<Eigen::Vector2d>& tip, bool touching, const std::string& caption) {
  const double unit = view.cols / 400.0;  // sizes relative to a 400-pixel-wide view
  if (tip) {
    const cv::Point c(static_cast<int>(std::lround(tip->x())), static_cast<int>(std::lround(tip->y())));
    const int r = std::max(3, static_cast<int>(std::lround(6 * unit)));
    const cv::Scalar colour = touching ? cv::Scalar(60, 230, 60) : cv::Scalar(40, 220, 255);
    cv::circle(view, c, r, colour, touching ? cv::FILLED : std::max(1, static_cast<int>(unit)), cv::LINE_AA);
    cv::line(view, c - cv::Point(2 * r, 0), c + cv::Point(2 * r, 0), colour, 1, cv::LINE_AA);
    cv::line(view, c - cv::Point(0, 2 * r), c + cv::Point(0, 2 * r), colour, 1, cv::LINE_AA);
  }
  if (!caption.empty()) {
    const double scale = 0.4 * unit;
    cv::putText(view, caption, cv::Point(static_cast<int>(6 * unit), static_cast<int>(16 * unit)), cv::FONT_HERSHEY_SIMPLEX, scale,
                cv::Scalar(0, 0, 0), std::max(2, static_cast<int>(3 * unit)), cv::LINE_AA);
    cv::putText(view, caption, cv::Point(static_cast<int>(6 * unit), static_cast<int>(16 * unit)), cv::FONT_HERSHEY_SIMPLEX, scale,
                cv::Scalar(255, 255, 255), std::max(1, static_cast<int>(unit)), cv::LINE_AA);
  }
}

cv::Mat RenderInteractiveView(const RayTracer& tracer, const Display& display, const Emulator& emulator, const Eigen::Vector3d& eye,
                              int64_t* rays) {
  return emulator.Render(RenderModulesSeenFrom(tracer, display, emulator, eye, rays), eye).image;
}

}  // namespace lfd
