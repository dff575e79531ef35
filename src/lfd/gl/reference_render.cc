#include "lfd/gl/reference_render.h"

#include <cmath>
#include <map>

#include <opencv2/core.hpp>

#include "lfd/util/error.h"

namespace lfd {

Scene SceneOfTriangles(const EyeFrame& frame, const EyeToDisplay& mapping) {
  Scene scene;
  scene.name = "gl frame";
  scene.lighting.ambient = 1.0;
  scene.lighting.diffuse = 0.0;
  scene.background = Eigen::Vector3f(frame.clear_colour.x(), frame.clear_colour.y(), frame.clear_colour.z());
  std::map<std::array<float, 3>, size_t> by_colour;
  for (const EyeTriangle& t : frame.triangles) {
    const std::array<float, 3> key = {t.colour[0].x(), t.colour[0].y(), t.colour[0].z()};
    auto it = by_colour.find(key);
    if (it == by_colour.end()) {
      Mesh m;
      m.name = "colour " + std::to_string(by_colour.size());
      m.object_id = static_cast<int>(by_colour.size()) + 1;
      m.colour = Eigen::Vector3f(key[0], key[1], key[2]);
      it = by_colour.emplace(key, scene.meshes.size()).first;
      scene.meshes.push_back(std::move(m));
    }
    Mesh& m = scene.meshes[it->second];
    const int base = static_cast<int>(m.positions.size());
    for (const Eigen::Vector3d& v : t.eye) m.positions.push_back(mapping.Apply(v).cast<float>());
    m.triangles.emplace_back(base, base + 1, base + 2);
  }
  scene.display_from_world = Sim3d(1.0, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  scene.roi.extents = Eigen::Vector3d::Constant(1000.0);
  return scene;
}

ModuleComparison CompareModule(const ModuleRender& gl, const cv::Mat& reference_colour, const cv::Mat& reference_depth, int module) {
  LFD_REQUIRE(gl.colour.size() == reference_colour.size() && gl.depth.size() == reference_depth.size(),
              "gl compare: module {}: the images differ in size", module);
  ModuleComparison c;
  c.module = module;
  c.psnr_db = cv::PSNR(gl.colour, reference_colour);
  int64_t both = 0, mismatch = 0;
  double sum = 0;
  for (int y = 0; y < gl.depth.rows; ++y) {
    for (int x = 0; x < gl.depth.cols; ++x) {
      const float a = gl.depth.at<float>(y, x), b = reference_depth.at<float>(y, x);
      const bool ha = std::isfinite(a), hb = std::isfinite(b);
      if (ha && hb) {
        const double d = std::abs(static_cast<double>(a) - b);
        sum += d;
        c.max_abs_dz_mm = std::max(c.max_abs_dz_mm, d);
        ++both;
      } else if (ha != hb && !(std::isnan(b) && !ha)) {
        ++mismatch;  // NaN in the reference: the pixel's light misses the screen; the back end draws nothing there either
      }
    }
  }
  c.mean_abs_dz_mm = both > 0 ? sum / static_cast<double>(both) : 0.0;
  const auto differ = [](const cv::Vec3b& p, const cv::Vec3b& q) {
    return std::abs(p[0] - q[0]) > 48 || std::abs(p[1] - q[1]) > 48 || std::abs(p[2] - q[2]) > 48;
  };
  int64_t wrong = 0, edges = 0;
  for (int y = 0; y < gl.colour.rows; ++y) {
    for (int x = 0; x < gl.colour.cols; ++x) {
      const cv::Vec3b r = reference_colour.at<cv::Vec3b>(y, x);
      wrong += differ(gl.colour.at<cv::Vec3b>(y, x), r);
      edges += (x + 1 < gl.colour.cols && differ(r, reference_colour.at<cv::Vec3b>(y, x + 1))) ||
               (y + 1 < gl.colour.rows && differ(r, reference_colour.at<cv::Vec3b>(y + 1, x)));
    }
  }
  c.mean_edge_offset_px = edges > 0 ? static_cast<double>(wrong) / static_cast<double>(edges) : 0.0;
  c.coverage_mismatch = static_cast<double>(mismatch) / static_cast<double>(gl.depth.total());
  return c;
}

}  // namespace lfd
