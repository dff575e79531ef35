#include "lfd/display/display.h"

#include <algorithm>
#include <cmath>

#include "lfd/display/display_geometry.h"
#include "lfd/util/check.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

constexpr double kDeg = M_PI / 180.0;

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

double DistanceFillingWidth(int count, double angular_resolution_deg, double screen_width_mm) {
  const double pitch = screen_width_mm / count;
  return pitch / (2.0 * std::tan(0.5 * angular_resolution_deg * kDeg));
}

std::vector<ModuleProjection> GenerateModules(const GeneratedModules& g, double screen_width_mm,
                                              double screen_height_mm, const std::string& source) {
  LFD_REQUIRE(g.count >= 2, "{}: modules.generate.count: expected at least 2 modules, got {}",
              source, g.count);
  LFD_REQUIRE(g.width > 0 && g.height > 0,
              "{}: modules.generate.resolution: expected positive width and height, got {}×{}",
              source, g.width, g.height);
  LFD_REQUIRE(g.fov_deg > 0.0 && g.fov_deg < 180.0,
              "{}: modules.generate.fov_deg: expected an angle in (0, 180), got {}", source,
              g.fov_deg);
  LFD_REQUIRE(g.angular_resolution_deg > 0.0 && g.angular_resolution_deg < g.fov_deg,
              "{}: modules.generate.angular_resolution_deg: expected an angle in (0, fov_deg), "
              "got {}",
              source, g.angular_resolution_deg);
  LFD_REQUIRE(g.distance_mm > 0.0, "{}: modules.generate.distance_mm: expected > 0, got {}",
              source, g.distance_mm);
  // Adjacent modules subtend the angular resolution at the screen centre.
  const double pitch = 2.0 * g.distance_mm * std::tan(0.5 * g.angular_resolution_deg * kDeg);
  const double span = pitch * g.count;
  LFD_REQUIRE(span <= screen_width_mm * (1.0 + 1e-9),
              "{}: modules.generate: {} modules at {} mm spacing span {:.1f} mm, wider than the "
              "screen ({} mm) between the side mirrors; expected distance_mm ≤ {:.1f}",
              source, g.count, pitch, span, screen_width_mm,
              DistanceFillingWidth(g.count, g.angular_resolution_deg, screen_width_mm));
  // Vertically every module covers exactly the screen height.
  const double fov_y_deg = 2.0 * std::atan(0.5 * screen_height_mm / g.distance_mm) / kDeg;
  std::vector<ModuleProjection> modules;
  modules.reserve(static_cast<size_t>(g.count));
  for (int i = 0; i < g.count; ++i) {
    const Eigen::Vector3d centre((i - 0.5 * (g.count - 1)) * pitch, 0.0, -g.distance_mm);
    modules.push_back(ModuleProjection::Pinhole(
        centre, Eigen::Matrix3d::Identity(), g.fov_deg, fov_y_deg,
        Eigen::Vector2d(0.5 * g.width, 0.5 * g.height), g.width, g.height, CubicWarp{},
        fmt::format("{}: module {}", source, i)));
  }
  return modules;
}

Display::Display(DisplayDescription description, const std::string& source)
    : d_(std::move(description)) {
  auto positive = [&](double v, const char* field) {
    LFD_REQUIRE(std::isfinite(v) && v > 0.0, "{}: {}: expected a positive number, got {}", source,
                field, v);
  };
  // Physical sizes are bounded (docs/formats.md, "Display JSON"), so that nothing derived from
  // them (module distances, pixel footprints, the 2D-equivalent resolution) can overflow.
  auto length = [&](double v, double lowest, const char* field) {
    LFD_REQUIRE(std::isfinite(v) && v >= lowest && v <= kMaxDisplayLengthMm,
                "{}: {}: expected {}…{} mm, got {}", source, field, lowest, kMaxDisplayLengthMm, v);
  };
  length(d_.screen_width_mm, kMinScreenSideMm, "screen.width_mm");
  length(d_.screen_height_mm, kMinScreenSideMm, "screen.height_mm");
  positive(d_.observer_distance_mm, "observer.distance_mm");
  length(d_.observer_distance_mm, 0.0, "observer.distance_mm");
  length(d_.observer_height_mm, -kMaxDisplayLengthMm, "observer.height_mm");
  length(d_.observer_x_mm, -kMaxDisplayLengthMm, "observer.x_mm");
  LFD_REQUIRE(d_.eta >= 0.0 && d_.eta <= 1.0, "{}: eta: expected a number in [0, 1], got {}",
              source, d_.eta);
  if (d_.horizontal_diffusion_deg) positive(*d_.horizontal_diffusion_deg, "screen.horizontal_diffusion_deg");
  if (d_.comfortable_front_mm) positive(*d_.comfortable_front_mm, "comfortable_depth_mm.front");
  if (d_.comfortable_back_mm) positive(*d_.comfortable_back_mm, "comfortable_depth_mm.back");
  if (d_.comfortable_front_mm) length(*d_.comfortable_front_mm, 0.0, "comfortable_depth_mm.front");
  if (d_.comfortable_back_mm) length(*d_.comfortable_back_mm, 0.0, "comfortable_depth_mm.back");
  if (d_.generated) length(d_.generated->distance_mm, 0.0, "modules.generate.distance_mm");
  LFD_REQUIRE(d_.modules_per_node >= 1,
              "{}: nodes.modules_per_node: expected a positive integer, got {}", source,
              d_.modules_per_node);
  if (d_.generated) {
    d_.modules = GenerateModules(*d_.generated, d_.screen_width_mm, d_.screen_height_mm, source);
  }
  LFD_REQUIRE(d_.modules.size() >= 2, "{}: modules: expected at least 2 modules, got {}", source,
              d_.modules.size());
  for (int i = 0; i < num_modules(); ++i) {
    const ModuleProjection& m = module(i);
    LFD_REQUIRE(m.centre().allFinite() && m.centre().cwiseAbs().maxCoeff() <= kMaxDisplayLengthMm,
                "{}: modules.list[{}]: module centre ({}, {}, {}) mm: expected every coordinate within ±{} mm", source,
                i, m.centre().x(), m.centre().y(), m.centre().z(), kMaxDisplayLengthMm);
    LFD_REQUIRE(m.centre().z() < 0.0,
                "{}: modules.list[{}]: module centre must lie behind the screen (z < 0), got z = {}",
                source, i, m.centre().z());
    if (d_.mirrors) {
      LFD_REQUIRE(std::abs(m.centre().x()) < 0.5 * d_.screen_width_mm,
                  "{}: modules.list[{}]: module centre x = {} lies outside the side mirrors at "
                  "x = ±{}",
                  source, i, m.centre().x(), 0.5 * d_.screen_width_mm);
    }
    const Eigen::Vector2d middle(0.5 * m.width(), 0.5 * m.height());
    LFD_REQUIRE(TraceModulePixel(*this, i, middle).has_value(),
                "{}: modules.list[{}]: the module's central pixel does not reach the screen "
                "(check its orientation and field of view)",
                source, i);
  }
  MeasureFigures(source);
  LFD_REQUIRE(d_.modules_per_node <= num_modules(),
              "{}: nodes.modules_per_node: expected at most the module count {}, got {}", source,
              num_modules(), d_.modules_per_node);
}

void Display::MeasureFigures(const std::string& source) {
  // Field of view: the full horizontal angle over which light leaves the screen, from the
  // outer edges of every module's viewport (reflected light included).
  double min_angle = 1e9, max_angle = -1e9;
  for (int i = 0; i < num_modules(); ++i) {
    const ModuleProjection& m = module(i);
    for (double u : {0.0, static_cast<double>(m.width())}) {
      for (double v : {0.5, 0.5 * m.height(), m.height() - 0.5}) {
        const auto hit = TraceModulePixel(*this, i, Eigen::Vector2d(u, v));
        if (!hit) continue;
        const Eigen::Vector3d dir = hit->EmittedDirection();
        const double a = std::atan2(dir.x(), dir.z());
        min_angle = std::min(min_angle, a);
        max_angle = std::max(max_angle, a);
      }
    }
  }
  fov_deg_ = max_angle > min_angle ? (max_angle - min_angle) / kDeg : 0.0;

  // Angular resolution: the angle between the two adjacent modules nearest the screen normal,
  // seen from the screen centre (modules further out subtend slightly less).
  std::vector<double> angles;
  for (const auto& m : d_.modules) angles.push_back(std::atan2(m.centre().x(), -m.centre().z()));
  std::sort(angles.begin(), angles.end());
  double best_mid = 1e9;
  for (size_t i = 0; i + 1 < angles.size(); ++i) {
    const double mid = std::abs(0.5 * (angles[i] + angles[i + 1]));
    if (mid < best_mid && angles[i + 1] > angles[i]) {
      best_mid = mid;
      angular_resolution_deg_ = (angles[i + 1] - angles[i]) / kDeg;
    }
  }

  // s0: the vertical footprint on the screen of one module pixel (median over modules); the
  // vertical screen direction is diffuse, so a module's rows are the screen's rows.
  std::vector<double> footprints;
  for (int i = 0; i < num_modules(); ++i) {
    const ModuleProjection& m = module(i);
    const double u = 0.5 * m.width(), v = 0.5 * m.height();
    const auto a = TraceModulePixel(*this, i, Eigen::Vector2d(u, v - 0.5));
    const auto b = TraceModulePixel(*this, i, Eigen::Vector2d(u, v + 0.5));
    if (a && b) footprints.push_back((a->point - b->point).norm());
  }
  pixel_size_mm_ = Median(footprints);
  LFD_CHECK_GT(pixel_size_mm_, 0.0);
  // In double, and checked before the conversion: a screen of 1e308 mm made this
  // -2147483648 (a conversion out of int's range, undefined), one of 1e6 mm a 669194-pixel-wide
  // view that later commands render.
  const double width_px = std::floor(d_.screen_width_mm / pixel_size_mm_ + 1e-6);
  const double height_px = std::floor(d_.screen_height_mm / pixel_size_mm_ + 1e-6);
  LFD_REQUIRE(width_px >= 1.0 && width_px <= kMaxEquivalentResolution && height_px >= 1.0 &&
                  height_px <= kMaxEquivalentResolution,
              "{}: screen: {} × {} mm in pixels of s0 = {:.4g} mm (a module pixel's footprint) is a 2D-equivalent "
              "resolution of {:.0f}×{:.0f}; expected 1…{} pixels per side (check screen.width_mm, screen.height_mm "
              "and the modules' resolution)",
              source, d_.screen_width_mm, d_.screen_height_mm, pixel_size_mm_, width_px, height_px,
              kMaxEquivalentResolution);
  equivalent_width_ = static_cast<int>(width_px);
  equivalent_height_ = static_cast<int>(height_px);

  const double derived = (kComfortableFeatureFactor - 1.0) * pixel_size_mm_ /
                         (2.0 * std::tan(0.5 * angular_resolution_deg_ * kDeg));
  comfortable_front_mm_ = d_.comfortable_front_mm.value_or(derived);
  comfortable_back_mm_ = d_.comfortable_back_mm.value_or(derived);
}

double Display::SpatialResolutionMm(double z_mm) const {
  return pixel_size_mm_ + 2.0 * std::abs(z_mm) * std::tan(0.5 * angular_resolution_deg_ * kDeg);
}

int Display::num_nodes() const {
  return (num_modules() + d_.modules_per_node - 1) / d_.modules_per_node;
}

std::pair<int, int> Display::ModulesOfNode(int node) const {
  LFD_REQUIRE(node >= 0 && node < num_nodes(), "display {}: node {} out of range [0, {})",
              d_.name, node, num_nodes());
  const int first = node * d_.modules_per_node;
  return {first, std::min(num_modules(), first + d_.modules_per_node)};
}

int Display::NodeOfModule(int module) const {
  LFD_REQUIRE(module >= 0 && module < num_modules(), "display {}: module {} out of range [0, {})",
              d_.name, module, num_modules());
  return module / d_.modules_per_node;
}

}  // namespace lfd
