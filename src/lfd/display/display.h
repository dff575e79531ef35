#pragma once
// The display model (thesis 2.1–2.4, DESIGN.md "The display model"): a holographic screen on
// the plane z = 0 of the display frame (mm; x right, y up, z towards the viewers), projection
// modules behind it, optional side mirrors on the planes x = ±W/2, and the observer line the
// display was calibrated for.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lfd/display/module_projection.h"

namespace lfd {

// How the modules of a generated display were described (kept for `display info` and plots).
struct GeneratedModules {
  int count = 0;
  int width = 0, height = 0;       // viewport resolution, pixels
  double distance_mm = 0.0;        // module plane at z = −distance
  double fov_deg = 0.0;            // horizontal projection angle of every module
  double angular_resolution_deg = 0.0;
};

struct DisplayDescription {
  std::string name;
  std::string description;
  double screen_width_mm = 0.0;
  double screen_height_mm = 0.0;
  // Width of the screen's horizontal diffusion kernel; defaults to the angular resolution.
  std::optional<double> horizontal_diffusion_deg;
  bool mirrors = true;
  // Observer line y = observer_height_mm, z = observer_distance_mm; V_x = observer_x_mm.
  double observer_distance_mm = 0.0;
  double observer_height_mm = 0.0;
  double observer_x_mm = 0.0;
  double eta = 1.0;  // 1: holographic transform, 0: plain 2D perspective from V (thesis 2.4)
  // Comfortable depth range in front of (z > 0) and behind the screen; derived from s(z) when
  // not given (see kComfortableFeatureFactor).
  std::optional<double> comfortable_front_mm, comfortable_back_mm;
  int modules_per_node = 1;
  std::optional<GeneratedModules> generated;
  std::vector<ModuleProjection> modules;
};

class Display {
 public:
  // When the comfortable depth is not given, it is where the smallest displayable feature
  // s(z) grows to this many screen pixels s0 (a choice of ours; the thesis fits its scenes
  // into 1 m on the 72-inch display, where s(±500 mm) ≈ 5.7·s0).
  static constexpr double kComfortableFeatureFactor = 4.0;
  // Bounds on what a display may be (docs/formats.md, "Display JSON"): every length and
  // position within kMaxDisplayLengthMm (100 m, as the eyes lfd renders for), screen sides at
  // least kMinScreenSideMm, and a 2D-equivalent resolution of 1…kMaxEquivalentResolution
  // pixels per side (the largest image lfd renders or reads).
  static constexpr double kMaxDisplayLengthMm = 1e5;
  static constexpr double kMinScreenSideMm = 1.0;
  static constexpr int kMaxEquivalentResolution = 16384;

  // Validates (InputError naming `source` and the field) and derives the display's figures.
  explicit Display(DisplayDescription description, const std::string& source = "display");

  const std::string& name() const { return d_.name; }
  const std::string& description() const { return d_.description; }
  const DisplayDescription& spec() const { return d_; }

  double screen_width_mm() const { return d_.screen_width_mm; }
  double screen_height_mm() const { return d_.screen_height_mm; }
  bool mirrors() const { return d_.mirrors; }
  double eta() const { return d_.eta; }
  // V, the central observer position on the observer line.
  Eigen::Vector3d observer() const {
    return {d_.observer_x_mm, d_.observer_height_mm, d_.observer_distance_mm};
  }

  int num_modules() const { return static_cast<int>(d_.modules.size()); }
  const ModuleProjection& module(int i) const { return d_.modules.at(static_cast<size_t>(i)); }

  // Measured from the modules (not copied from the description), see display.cc.
  double fov_deg() const { return fov_deg_; }
  double angular_resolution_deg() const { return angular_resolution_deg_; }
  double horizontal_diffusion_deg() const {
    return d_.horizontal_diffusion_deg.value_or(angular_resolution_deg_);
  }
  double pixel_size_mm() const { return pixel_size_mm_; }  // s0
  // Single-view 2D-equivalent resolution: the screen in pixels of size s0 (thesis 4.6).
  int equivalent_width() const { return equivalent_width_; }
  int equivalent_height() const { return equivalent_height_; }

  // s(z) = s0 + 2·|z|·tan(Φ/2) (thesis eq. 2.1): the smallest displayable feature at depth z.
  double SpatialResolutionMm(double z_mm) const;
  double comfortable_front_mm() const { return comfortable_front_mm_; }
  double comfortable_back_mm() const { return comfortable_back_mm_; }
  double depth_budget_mm() const { return comfortable_front_mm_ + comfortable_back_mm_; }

  // Render nodes: node n drives modules [first, last).
  int modules_per_node() const { return d_.modules_per_node; }
  int num_nodes() const;
  std::pair<int, int> ModulesOfNode(int node) const;
  int NodeOfModule(int module) const;

 private:
  void MeasureFigures(const std::string& source);

  DisplayDescription d_;
  double fov_deg_ = 0.0, angular_resolution_deg_ = 0.0, pixel_size_mm_ = 0.0;
  int equivalent_width_ = 0, equivalent_height_ = 0;
  double comfortable_front_mm_ = 0.0, comfortable_back_mm_ = 0.0;
};

// Module projections of a generated display: `count` modules in a row at z = −distance,
// spaced so that adjacent ones subtend the angular resolution at the screen centre, each
// projecting `fov_deg` horizontally and exactly the screen height vertically.
std::vector<ModuleProjection> GenerateModules(const GeneratedModules& g, double screen_width_mm,
                                              double screen_height_mm, const std::string& source);

// The module distance at which `count` modules at the given angular resolution fill the
// screen width between the mirrors.
double DistanceFillingWidth(int count, double angular_resolution_deg, double screen_width_mm);

}  // namespace lfd
