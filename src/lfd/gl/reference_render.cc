#include "lfd/gl/reference_render.h"

#include <cmath>
#include <map>

#include <opencv2/core.hpp>

#include "lfd/scene/model_loading.h"
#include "lfd/util/error.h"
#include "lfd/util/json.h"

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

DrawnModel ReadDrawnModel(const std::filesystem::path& file) {
  const JsonValue j = JsonValue::Load(file);
  j.ExpectOnlyKeys({"model", "projection", "tint", "instances"});
  DrawnModel d;
  d.model = j.Get("model").AsString();
  const auto matrix = [](const JsonValue& v) {
    const std::array<double, 16> a = v.AsDoubleArray<16>();
    return Eigen::Matrix4d(Eigen::Map<const Eigen::Matrix4d>(a.data()));  // column-major
  };
  d.projection = matrix(j.Get("projection"));
  if (j.Has("tint")) d.tint = Eigen::Vector3d(j.Get("tint").AsDoubleArray<3>().data()).cast<float>();
  for (const JsonValue& m : j.Get("instances").Elements()) d.eye_from_model.push_back(matrix(m));
  LFD_REQUIRE(!d.eye_from_model.empty(), "{}: instances: expected at least one eye_from_model", file.string());
  return d;
}

Eigen::Matrix<double, 3, 4> ShaderDisplayFromEye(const EyeToDisplay& mapping, const Eigen::Matrix4d& projection, const Display& display) {
  // P = V·(1 − w/c) + (kx·x, ky·y, 0)/c with (x, y, ·, w) = projection · eye.
  const Eigen::Vector3d v = display.observer();
  const double c = mapping.central_distance;
  Eigen::Matrix<double, 3, 4> m = -v * projection.row(3) / c;
  m.col(3) += v;
  m.row(0) += mapping.clip_kx * projection.row(0) / c;
  m.row(1) += mapping.clip_ky * projection.row(1) / c;
  return m;
}

Scene SceneOfDrawnModel(const DrawnModel& drawn, const EyeToDisplay& mapping, const Display& display, const Eigen::Vector4f& clear_colour) {
  Scene model;
  LoadModel(drawn.model, Eigen::Affine3d::Identity(), 1, model);
  Scene scene;
  scene.name = "drawn " + drawn.model;
  scene.lighting.ambient = 1.0;
  scene.lighting.diffuse = 0.0;
  scene.background = clear_colour.head<3>();
  scene.textures = model.textures;
  const Eigen::Matrix<double, 3, 4> display_from_eye = ShaderDisplayFromEye(mapping, drawn.projection, display);
  for (size_t i = 0; i < drawn.eye_from_model.size(); ++i) {
    for (const Mesh& mesh : model.meshes) {
      Mesh m = mesh;
      m.name = mesh.name + " #" + std::to_string(i);
      m.object_id = static_cast<int>(i) + 1;
      m.colour = mesh.colour.cwiseProduct(drawn.tint);
      const Eigen::Matrix<double, 3, 4> display_from_object = display_from_eye * drawn.eye_from_model[i] * mesh.world_from_object.matrix();
      for (Eigen::Vector3f& p : m.positions) p = (display_from_object * p.cast<double>().homogeneous()).cast<float>();
      m.world_from_object = Eigen::Affine3d::Identity();
      scene.meshes.push_back(std::move(m));
    }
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
