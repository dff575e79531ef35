#include "lfd/capture/rig_json.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "lfd/capture/presets_data.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"

namespace lfd {
namespace {

// Every length and position in a rig file is within ±kMaxRigLengthMm (docs/formats.md, "Rig
// JSON"), in the file's unit: so that camera poses, and every ray a camera casts, stay finite
// and far from float's limits. 1 km, beyond any camera rig.
constexpr double kMaxRigLengthMm = 1e6;

double MillimetresPerUnit(const std::string& unit) { return unit == "m" ? 1000.0 : unit == "cm" ? 10.0 : 1.0; }

// A length or coordinate of `j`, within the bound; `positive` for sizes.
double RigLength(const JsonValue& j, const std::string& unit, bool positive) {
  const double v = positive ? j.AsPositive() : j.AsDouble();
  const double bound = kMaxRigLengthMm / MillimetresPerUnit(unit);
  if (std::abs(v) > bound) j.Fail(fmt::format("{} {}…{:g} {} (1 km)", positive ? "a length of" : "a coordinate within",
                                               positive ? "0" : fmt::format("{:g}", -bound), bound, unit));
  return v;
}

template <size_t N>
std::array<double, N> RigLengths(const JsonValue& j, const std::string& unit) {
  std::array<double, N> out = j.AsDoubleArray<N>();
  for (size_t i = 0; i < N; ++i) out[i] = RigLength(j.At(i), unit, false);
  return out;
}

Eigen::Matrix3d Matrix3FromJson(const JsonValue& j) {
  if (!j.IsArray() || j.Size() != 3) j.Fail("a 3×3 matrix (3 rows of 3 numbers)");
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    const auto row = j.At(static_cast<size_t>(r)).AsDoubleArray<3>();
    for (int c = 0; c < 3; ++c) m(r, c) = row[static_cast<size_t>(c)];
  }
  return m;
}

nlohmann::json Matrix3ToJson(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

Camera CameraFromJson(const JsonValue& j, size_t index, const std::string& unit) {
  j.ExpectOnlyKeys({"name", "resolution", "K", "distortion", "R", "t"});
  Camera cam;
  cam.name = j.Has("name") ? j.Get("name").AsString() : fmt::format("cam{:03d}", index);
  std::tie(cam.width, cam.height) = j.Get("resolution").AsResolution();
  cam.K = Matrix3FromJson(j.Get("K"));
  if (j.Has("distortion")) {
    const JsonValue d = j.Get("distortion");
    const size_t n = d.Size();
    if (n != 4 && n != 5 && n != 8) d.Fail("4, 5 or 8 OpenCV coefficients (k1 k2 p1 p2 [k3 [k4 k5 k6]])");
    for (size_t i = 0; i < n; ++i) cam.distortion[i] = d.At(i).AsDouble();
  }
  const Eigen::Matrix3d r = Matrix3FromJson(j.Get("R"));
  if ((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0.0) {
    j.Get("R").Fail("a rotation matrix (orthonormal, determinant +1)");
  }
  const auto t = RigLengths<3>(j.Get("t"), unit);
  cam.camera_from_world = Rigid3d(Eigen::Quaterniond(r), Eigen::Vector3d(t[0], t[1], t[2]));
  cam.Check(j.source() + ": " + j.path());
  return cam;
}

// The fields every generated layout has: camera count, resolution, horizontal FOV.
struct CommonRigFields {
  int count, width, height;
  double fov_deg;
};

CommonRigFields CommonFieldsFromJson(const JsonValue& g) {
  CommonRigFields c;
  c.count = g.Get("count").AsPositiveInt();
  if (c.count < 2 || c.count > 1024) g.Get("count").Fail("2…1024 cameras");
  std::tie(c.width, c.height) = g.Get("resolution").AsResolution();
  c.fov_deg = g.Get("fov_deg").AsPositive();
  if (c.fov_deg >= 180.0) g.Get("fov_deg").Fail("an angle in (0, 180)");
  return c;
}

Rig GeneratedRigFromJson(const std::string& name, const JsonValue& g, const std::string& unit) {
  const std::string layout = g.Get("layout").AsString();
  if (layout == "linear") {
    g.ExpectOnlyKeys({"layout", "count", "baseline", "distance", "resolution", "fov_deg", "converge"});
    const CommonRigFields c = CommonFieldsFromJson(g);
    LinearRigOptions o;
    o.count = c.count;
    o.width = c.width;
    o.height = c.height;
    o.fov_deg = c.fov_deg;
    o.baseline = RigLength(g.Get("baseline"), unit, true);
    o.distance = RigLength(g.Get("distance"), unit, true);
    if (g.Has("converge")) o.converge = g.Get("converge").AsBool();
    return MakeLinearRig(name, o);
  }
  if (layout == "arc") {
    g.ExpectOnlyKeys({"layout", "count", "spacing_deg", "radius", "resolution", "fov_deg"});
    const CommonRigFields c = CommonFieldsFromJson(g);
    ArcRigOptions o;
    o.count = c.count;
    o.width = c.width;
    o.height = c.height;
    o.fov_deg = c.fov_deg;
    o.spacing_deg = g.Get("spacing_deg").AsPositive();
    o.radius = RigLength(g.Get("radius"), unit, true);
    if (o.spacing_deg * (o.count - 1) > 360.0) g.Get("spacing_deg").Fail("an arc of at most 360°");
    return MakeArcRig(name, o);
  }
  g.Get("layout").Fail("\"linear\" or \"arc\"");
}

}  // namespace

Rig RigFromJson(const JsonValue& json) {
  json.ExpectOnlyKeys({"name", "unit", "generate", "cameras", "roi"});
  const std::string name = json.Has("name") ? json.Get("name").AsString() : "rig";
  if (json.Has("generate") == json.Has("cameras")) {
    json.FailMessage("expected exactly one of \"generate\" or \"cameras\"");
  }
  // The unit first: the bounds on lengths are in it.
  std::string unit = Rig().unit;
  if (json.Has("unit")) {
    const JsonValue u = json.Get("unit");
    unit = u.AsString();
    if (unit != "m" && unit != "cm" && unit != "mm") u.Fail("\"m\", \"cm\" or \"mm\"");
  }
  Rig rig;
  if (json.Has("generate")) {
    rig = GeneratedRigFromJson(name, json.Get("generate"), unit);
  } else {
    rig.name = name;
    const JsonValue cams = json.Get("cameras");
    if (cams.Size() == 0) cams.Fail("a list of at least one camera");
    for (size_t i = 0; i < cams.Size(); ++i) rig.cameras.push_back(CameraFromJson(cams.At(i), i, unit));
  }
  rig.unit = unit;
  if (json.Has("roi")) {
    const JsonValue roi = json.Get("roi");
    roi.ExpectOnlyKeys({"centre", "extents"});
    const auto c = RigLengths<3>(roi.Get("centre"), unit);
    const auto e = RigLengths<3>(roi.Get("extents"), unit);
    for (size_t k = 0; k < 3; ++k) {
      if (!(e[k] > 0.0)) roi.Get("extents").At(k).Fail("a positive size");
    }
    rig.roi = RegionOfInterest{Eigen::Vector3d(c[0], c[1], c[2]), Eigen::Vector3d(e[0], e[1], e[2])};
  }
  rig.Check(json.source());
  return rig;
}

nlohmann::json RigToJson(const Rig& rig) {
  nlohmann::json cams = nlohmann::json::array();
  for (const Camera& c : rig.cameras) {
    nlohmann::json j;
    j["name"] = c.name;
    j["resolution"] = {c.width, c.height};
    j["K"] = Matrix3ToJson(c.K);
    if (c.HasDistortion()) j["distortion"] = c.distortion;
    j["R"] = Matrix3ToJson(c.camera_from_world.rotation.toRotationMatrix());
    const Eigen::Vector3d& t = c.camera_from_world.translation;
    j["t"] = {t.x(), t.y(), t.z()};
    cams.push_back(j);
  }
  nlohmann::json j = {{"name", rig.name}, {"unit", rig.unit}, {"cameras", cams}};
  if (rig.roi) {
    const auto& c = rig.roi->centre;
    const auto& e = rig.roi->extents;
    j["roi"] = {{"centre", {c.x(), c.y(), c.z()}}, {"extents", {e.x(), e.y(), e.z()}}};
  }
  return j;
}

Rig LoadRigFile(const std::filesystem::path& file) { return RigFromJson(JsonValue::Load(file)); }

void WriteRigFile(const Rig& rig, const std::filesystem::path& file) {
  WriteJsonFile(file, RigToJson(rig));
}

std::vector<std::string> RigPresetNames() { return PresetNames(kRigPresets); }

Rig LoadRigPreset(const std::string& name) {
  return RigFromJson(ParsePreset(kRigPresets, name, "rig"));
}

Rig LoadRig(const std::string& name_or_file) {
  return LooksLikeFilePath(name_or_file) ? LoadRigFile(name_or_file) : LoadRigPreset(name_or_file);
}

}  // namespace lfd
