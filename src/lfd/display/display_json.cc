#include "lfd/display/display_json.h"

#include <algorithm>
#include <tuple>

#include "lfd/display/presets_data.h"
#include "lfd/geometry/rigid3.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"

namespace lfd {
namespace {

CubicWarp WarpFromJson(const JsonValue& j) {
  j.ExpectOnlyKeys({"u", "v"});
  CubicWarp w;
  const auto u = j.Get("u").AsDoubleArray<10>();
  const auto v = j.Get("v").AsDoubleArray<10>();
  std::copy(u.begin(), u.end(), w.du.begin());
  std::copy(v.begin(), v.end(), w.dv.begin());
  return w;
}

ModuleProjection ListedModuleFromJson(const JsonValue& j) {
  j.ExpectOnlyKeys({"centre_mm", "resolution", "projection", "fov_deg", "rotation_deg",
                    "principal_point_px", "warp"});
  const auto [width, height] = j.Get("resolution").AsResolution();
  const CubicWarp warp = j.Has("warp") ? WarpFromJson(j.Get("warp")) : CubicWarp{};
  const std::string what = j.source() + ": " + j.path();
  if (j.Has("projection")) {
    if (j.Has("fov_deg") || j.Has("rotation_deg") || j.Has("principal_point_px")) {
      j.Get("projection").FailMessage(
          "give either a projection matrix or fov_deg/rotation_deg/principal_point_px, not both");
    }
    const JsonValue p = j.Get("projection");
    if (p.Size() != 3) p.Fail("a 3×4 matrix (3 rows of 4 numbers)");
    Eigen::Matrix<double, 3, 4> m;
    for (int r = 0; r < 3; ++r) {
      const auto row = p.At(static_cast<size_t>(r)).AsDoubleArray<4>();
      for (int c = 0; c < 4; ++c) m(r, c) = row[static_cast<size_t>(c)];
    }
    ModuleProjection module = ModuleProjection::FromMatrix(m, width, height, warp, what);
    if (j.Has("centre_mm")) {
      const auto c = j.Get("centre_mm").AsDoubleArray<3>();
      const Eigen::Vector3d given(c[0], c[1], c[2]);
      if ((given - module.centre()).norm() > 0.5) {
        j.Get("centre_mm").FailMessage(fmt::format(
            "does not match the projection matrix's centre ({:.2f}, {:.2f}, {:.2f}) within 0.5 mm",
            module.centre().x(), module.centre().y(), module.centre().z()));
      }
    }
    return module;
  }
  const auto c = j.Get("centre_mm").AsDoubleArray<3>();
  const auto fov = j.Get("fov_deg").AsDoubleArray<2>();
  for (size_t i = 0; i < 2; ++i) {
    if (!(fov[i] > 0.0 && fov[i] < 180.0)) j.Get("fov_deg").At(i).Fail("an angle in (0, 180)");
  }
  Eigen::Matrix3d display_from_module = Eigen::Matrix3d::Identity();
  if (j.Has("rotation_deg")) {
    const auto r = j.Get("rotation_deg").AsDoubleArray<3>();
    display_from_module = RotationFromYawPitchRollDeg(r[0], r[1], r[2]);
  }
  Eigen::Vector2d pp(0.5 * width, 0.5 * height);
  if (j.Has("principal_point_px")) {
    const auto p = j.Get("principal_point_px").AsDoubleArray<2>();
    pp = Eigen::Vector2d(p[0], p[1]);
  }
  return ModuleProjection::Pinhole(Eigen::Vector3d(c[0], c[1], c[2]),
                                   display_from_module.transpose(), fov[0], fov[1], pp, width,
                                   height, warp, what);
}

GeneratedModules GeneratedFromJson(const JsonValue& j, double screen_width_mm) {
  j.ExpectOnlyKeys({"count", "resolution", "distance_mm", "fov_deg", "angular_resolution_deg"});
  GeneratedModules g;
  g.count = j.Get("count").AsPositiveInt();
  if (g.count < 2 || g.count > 1024) j.Get("count").Fail("2…1024 modules");
  std::tie(g.width, g.height) = j.Get("resolution").AsResolution();
  g.fov_deg = j.Get("fov_deg").AsPositive();
  if (g.fov_deg >= 180.0) j.Get("fov_deg").Fail("an angle in (0, 180)");
  g.angular_resolution_deg = j.Get("angular_resolution_deg").AsPositive();
  if (g.angular_resolution_deg >= g.fov_deg) {
    j.Get("angular_resolution_deg").Fail("an angle smaller than fov_deg");
  }
  g.distance_mm = j.Has("distance_mm")
                      ? j.Get("distance_mm").AsPositive()
                      : DistanceFillingWidth(g.count, g.angular_resolution_deg, screen_width_mm);
  return g;
}

}  // namespace

Display DisplayFromJson(const JsonValue& json) {
  // "calibration": what `lfd display calibrate` says of how it made the modules (a record, not read).
  json.ExpectOnlyKeys({"name", "description", "screen", "modules", "mirrors", "observer", "eta",
                       "comfortable_depth_mm", "nodes", "calibration"});
  DisplayDescription d;
  d.name = json.Has("name") ? json.Get("name").AsString() : "display";
  if (json.Has("description")) d.description = json.Get("description").AsString();

  const JsonValue screen = json.Get("screen");
  screen.ExpectOnlyKeys({"width_mm", "height_mm", "horizontal_diffusion_deg"});
  d.screen_width_mm = screen.Get("width_mm").AsPositive();
  d.screen_height_mm = screen.Get("height_mm").AsPositive();
  if (screen.Has("horizontal_diffusion_deg")) {
    d.horizontal_diffusion_deg = screen.Get("horizontal_diffusion_deg").AsPositive();
  }

  const JsonValue modules = json.Get("modules");
  modules.ExpectOnlyKeys({"generate", "list"});
  if (modules.Has("generate") == modules.Has("list")) {
    modules.FailMessage("expected exactly one of \"generate\" or \"list\"");
  }
  if (modules.Has("generate")) {
    d.generated = GeneratedFromJson(modules.Get("generate"), d.screen_width_mm);
  } else {
    const JsonValue list = modules.Get("list");
    if (list.Size() < 2) list.Fail("a list of at least 2 modules");
    for (const JsonValue& m : list.Elements()) d.modules.push_back(ListedModuleFromJson(m));
  }

  if (json.Has("mirrors")) d.mirrors = json.Get("mirrors").AsBool();

  const JsonValue observer = json.Get("observer");
  observer.ExpectOnlyKeys({"distance_mm", "height_mm", "x_mm"});
  d.observer_distance_mm = observer.Get("distance_mm").AsPositive();
  if (observer.Has("height_mm")) d.observer_height_mm = observer.Get("height_mm").AsDouble();
  if (observer.Has("x_mm")) d.observer_x_mm = observer.Get("x_mm").AsDouble();

  if (json.Has("eta")) {
    const JsonValue eta = json.Get("eta");
    d.eta = eta.AsDouble();
    if (d.eta < 0.0 || d.eta > 1.0) eta.Fail("a number in [0, 1]");
  }
  if (json.Has("comfortable_depth_mm")) {
    const JsonValue c = json.Get("comfortable_depth_mm");
    c.ExpectOnlyKeys({"front", "back"});
    d.comfortable_front_mm = c.Get("front").AsPositive();
    d.comfortable_back_mm = c.Get("back").AsPositive();
  }
  if (json.Has("nodes")) {
    const JsonValue nodes = json.Get("nodes");
    nodes.ExpectOnlyKeys({"modules_per_node"});
    d.modules_per_node = nodes.Get("modules_per_node").AsPositiveInt();
  }
  return Display(std::move(d), json.source());
}

Display LoadDisplayFile(const std::filesystem::path& file) {
  return DisplayFromJson(JsonValue::Load(file));
}

std::vector<std::string> DisplayPresetNames() { return PresetNames(kDisplayPresets); }

Display LoadDisplayPreset(const std::string& name) {
  return DisplayFromJson(ParsePreset(kDisplayPresets, name, "display"));
}

JsonValue LoadDisplayJson(const std::string& name_or_file) {
  return LooksLikeFilePath(name_or_file) ? JsonValue::Load(name_or_file)
                                         : ParsePreset(kDisplayPresets, name_or_file, "display");
}

Display LoadDisplay(const std::string& name_or_file) {
  return LooksLikeFilePath(name_or_file) ? LoadDisplayFile(name_or_file) : LoadDisplayPreset(name_or_file);
}

}  // namespace lfd
