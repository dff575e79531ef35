#include "lfd/scene/scene_json.h"

#include <cmath>

#include "lfd/geometry/rigid3.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/model_loading.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

// Every number in a scene file is within ±kMaxSceneNumber (docs/formats.md, "Scene JSON"):
// positions, extents and scales in world units (metres) or millimetres, angles in degrees.
// Far beyond any scene, far from where the products of placement overflow or lose a float.
constexpr double kMaxSceneNumber = 1e6;

double Bounded(const JsonValue& j) {
  const double v = j.AsDouble();
  if (std::abs(v) > kMaxSceneNumber) j.Fail(fmt::format("a number within ±{:g}", kMaxSceneNumber));
  return v;
}

double BoundedPositive(const JsonValue& j) {
  const double v = j.AsPositive();
  if (v > kMaxSceneNumber) j.Fail(fmt::format("a positive number up to {:g}", kMaxSceneNumber));
  return v;
}

double BoundedNonNegative(const JsonValue& j) {
  j.AsNonNegative();
  return Bounded(j);
}

Eigen::Vector3d Vec3(const JsonValue& j) {
  j.AsDoubleArray<3>();  // the shape, named
  return {Bounded(j.At(0)), Bounded(j.At(1)), Bounded(j.At(2))};
}

}  // namespace

void FitRegionOfInterest(Scene& scene) {
  const Eigen::AlignedBox3d box = scene.Bounds();
  scene.roi.centre = box.center();
  scene.roi.extents = box.sizes().cwiseMax(1e-3 * box.sizes().maxCoeff());
  scene.viewpoint = scene.roi.centre + Eigen::Vector3d(0, 0, 1.5 * scene.roi.extents.maxCoeff());
}

Scene SceneFromJson(const JsonValue& json, const std::filesystem::path& base_folder) {
  json.ExpectOnlyKeys({"name", "models", "roi", "lighting", "background", "viewpoint",
                       "behind_screen_fraction", "placement_pitch_deg", "display_from_world"});
  Scene scene;
  scene.name = json.Has("name") ? json.Get("name").AsString() : "scene";
  const JsonValue models = json.Get("models");
  if (models.Size() == 0) models.Fail("a list of at least one model");
  for (size_t i = 0; i < models.Size(); ++i) {
    const JsonValue m = models.At(i);
    m.ExpectOnlyKeys({"file", "translation", "rotation_deg", "scale", "motion", "specular", "shininess"});
    const std::filesystem::path file = base_folder / m.Get("file").AsString();
    Eigen::Affine3d world_from_model = Eigen::Affine3d::Identity();
    if (m.Has("translation")) world_from_model.translate(Vec3(m.Get("translation")));
    if (m.Has("rotation_deg")) {
      const Eigen::Vector3d r = Vec3(m.Get("rotation_deg"));
      world_from_model.rotate(RotationFromYawPitchRollDeg(r.x(), r.y(), r.z()));
    }
    if (m.Has("scale")) world_from_model.scale(BoundedPositive(m.Get("scale")));
    const size_t first = scene.meshes.size();
    try {
      LoadModel(file, world_from_model, static_cast<int>(i), scene);
    } catch (const InputError& e) {
      ThrowInputError("{}: {}.file: {}", json.source(), m.path(), e.what());
    }
    // A highlight on every mesh of the model (Mesh::specular, Mesh::shininess).
    if (m.Has("specular")) {
      const double specular = BoundedNonNegative(m.Get("specular"));
      if (specular > 1.0) m.Get("specular").Fail("a highlight strength from 0 to 1");
      for (size_t k = first; k < scene.meshes.size(); ++k) scene.meshes[k].specular = static_cast<float>(specular);
    }
    if (m.Has("shininess")) {
      const double shininess = BoundedPositive(m.Get("shininess"));
      if (shininess > 10000) m.Get("shininess").Fail("a Blinn-Phong exponent more than 0, at most 10000");
      for (size_t k = first; k < scene.meshes.size(); ++k) scene.meshes[k].shininess = static_cast<float>(shininess);
    }
    if (m.Has("motion")) {
      const JsonValue motion = m.Get("motion");
      motion.ExpectOnlyKeys({"amplitude", "period_frames", "phase"});
      Motion mo;
      mo.amplitude = Vec3(motion.Get("amplitude"));
      if (motion.Has("period_frames")) mo.period_frames = BoundedPositive(motion.Get("period_frames"));
      if (motion.Has("phase")) mo.phase = Bounded(motion.Get("phase"));
      for (size_t k = first; k < scene.meshes.size(); ++k) scene.meshes[k].motion = mo;
    }
  }
  FitRegionOfInterest(scene);
  if (json.Has("roi")) {
    const JsonValue roi = json.Get("roi");
    roi.ExpectOnlyKeys({"centre", "extents"});
    scene.roi.centre = Vec3(roi.Get("centre"));
    scene.roi.extents = Vec3(roi.Get("extents"));
    for (size_t k = 0; k < 3; ++k) {
      if (!(scene.roi.extents[static_cast<Eigen::Index>(k)] > 0)) roi.Get("extents").At(k).Fail("a positive size");
    }
    scene.viewpoint = scene.roi.centre + Eigen::Vector3d(0, 0, 1.5 * scene.roi.extents.maxCoeff());
  }
  if (json.Has("viewpoint")) scene.viewpoint = Vec3(json.Get("viewpoint"));
  if (json.Has("lighting")) {
    const JsonValue l = json.Get("lighting");
    l.ExpectOnlyKeys({"direction", "ambient", "diffuse"});
    if (l.Has("direction")) {
      const Eigen::Vector3d d = Vec3(l.Get("direction"));
      if (d.norm() == 0.0) l.Get("direction").Fail("a non-zero direction");
      scene.lighting.direction_to_light = d.normalized();
    }
    if (l.Has("ambient")) scene.lighting.ambient = BoundedNonNegative(l.Get("ambient"));
    if (l.Has("diffuse")) scene.lighting.diffuse = BoundedNonNegative(l.Get("diffuse"));
  }
  if (json.Has("background")) {
    const Eigen::Vector3d b = Vec3(json.Get("background"));
    if (b.minCoeff() < 0 || b.maxCoeff() > 1) json.Get("background").Fail("an RGB colour in [0, 1]");
    scene.background = b.cast<float>();
  }
  if (json.Has("behind_screen_fraction")) {
    const JsonValue f = json.Get("behind_screen_fraction");
    scene.behind_screen_fraction = f.AsDouble();
    if (scene.behind_screen_fraction < 0 || scene.behind_screen_fraction > 1) f.Fail("a number in [0, 1]");
  }
  if (json.Has("placement_pitch_deg")) {
    const JsonValue p = json.Get("placement_pitch_deg");
    scene.placement_pitch_deg = p.AsDouble();
    if (std::abs(scene.placement_pitch_deg) > 60) p.Fail("an angle within ±60°");
  }
  if (json.Has("display_from_world")) {
    const JsonValue t = json.Get("display_from_world");
    t.ExpectOnlyKeys({"scale", "rotation_deg", "translation_mm"});
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
    if (t.Has("rotation_deg")) {
      const Eigen::Vector3d r = Vec3(t.Get("rotation_deg"));
      rotation = Eigen::Quaterniond(RotationFromYawPitchRollDeg(r.x(), r.y(), r.z()));
    }
    const Eigen::Vector3d translation = t.Has("translation_mm") ? Vec3(t.Get("translation_mm")) : Eigen::Vector3d::Zero();
    scene.display_from_world = Sim3d(BoundedPositive(t.Get("scale")), rotation, translation);
  }
  scene.Check(json.source());
  return scene;
}

Scene LoadSceneFile(const std::filesystem::path& file) {
  return SceneFromJson(JsonValue::Load(file), file.parent_path());
}

Scene LoadScene(const std::string& name_or_file) {
  if (IsBuiltinScene(name_or_file)) return MakeBuiltinScene(name_or_file);
  const std::filesystem::path path(name_or_file);
  if (IsModelFile(path)) {
    Scene scene;
    scene.name = path.stem().string();
    LoadModel(path, Eigen::Affine3d::Identity(), 0, scene);
    FitRegionOfInterest(scene);
    scene.Check(name_or_file);
    return scene;
  }
  if (path.extension() == ".json" || name_or_file.find('/') != std::string::npos) return LoadSceneFile(path);
  return MakeBuiltinScene(name_or_file);  // throws, listing the built-in names
}

nlohmann::json SceneSummaryJson(const Scene& scene) {
  const Eigen::AlignedBox3d b = scene.Bounds();
  auto v = [](const Eigen::Vector3d& p) { return nlohmann::json{p.x(), p.y(), p.z()}; };
  return {{"name", scene.name},
          {"meshes", scene.meshes.size()},
          {"triangles", scene.TriangleCount()},
          {"textures", scene.textures.size()},
          {"bounds", {{"min", v(b.min())}, {"max", v(b.max())}}},
          {"roi", {{"centre", v(scene.roi.centre)}, {"extents", v(scene.roi.extents)}}},
          {"viewpoint", v(scene.viewpoint)},
          {"unit", "m"}};
}

std::string SceneSummaryText(const Scene& scene) {
  const Eigen::AlignedBox3d b = scene.Bounds();
  return fmt::format(
      "scene {}\n  meshes                 {}\n  triangles              {}\n  textures               {}\n"
      "  bounds (m)             ({:.3f}, {:.3f}, {:.3f}) … ({:.3f}, {:.3f}, {:.3f})\n"
      "  region of interest (m) centre ({:.3f}, {:.3f}, {:.3f}), extents {:.3f} × {:.3f} × {:.3f}\n"
      "  viewpoint (m)          ({:.3f}, {:.3f}, {:.3f})\n",
      scene.name, scene.meshes.size(), scene.TriangleCount(), scene.textures.size(), b.min().x(),
      b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z(), scene.roi.centre.x(),
      scene.roi.centre.y(), scene.roi.centre.z(), scene.roi.extents.x(), scene.roi.extents.y(),
      scene.roi.extents.z(), scene.viewpoint.x(), scene.viewpoint.y(), scene.viewpoint.z());
}

}  // namespace lfd
