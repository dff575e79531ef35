#pragma once
// Camera rigs (thesis 2.7.1, Figure 2.7): horizontally arranged cameras in a line or on an
// arc around the scene centre, generated or read from calibration. World frame of a generated
// rig: the scene centre at the origin, y up, cameras on the +z side looking towards −z (as the
// display frame: viewers at +z).

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfd/capture/camera.h"
#include "lfd/geometry/region_of_interest.h"

namespace lfd {

enum class RigLayout { kLinear, kArc, kCustom };
const char* RigLayoutName(RigLayout layout);

struct Rig {
  std::string name;
  // Length unit of the world coordinates ("m", "cm" or "mm").
  std::string unit = "m";
  std::vector<Camera> cameras;
  // The region of interest of the captured scene, in the rig's world frame (captures write it).
  std::optional<RegionOfInterest> roi;

  double MillimetresPerUnit() const;
  void Check(const std::string& source) const;
};

// N cameras spread evenly over `baseline` (first to last camera centre) at distance
// `distance` from the scene centre: C_i = (−B/2 + B·i/(N−1), 0, D) (thesis eqs. 2.9–2.11).
struct LinearRigOptions {
  int count = 18;
  double baseline = 1.5;          // rig units
  double distance = 1.6;          // rig units, to the scene centre
  int width = 640, height = 480;  // pixels
  double fov_deg = 55.0;          // horizontal
  // false: parallel optical axes along −z; true: every camera turned to the scene centre.
  bool converge = false;
  void Check() const;
};

// N cameras `spacing_deg` apart on a horizontal arc of `radius` around the scene centre, each
// looking at the centre; the arc is centred on the +z axis.
struct ArcRigOptions {
  int count = 180;
  double spacing_deg = 1.0;
  double radius = 3.0;
  int width = 640, height = 480;
  double fov_deg = 40.0;
  void Check() const;
};

Rig MakeLinearRig(const std::string& name, const LinearRigOptions& options);
Rig MakeArcRig(const std::string& name, const ArcRigOptions& options);

// The camera whose optical centre is at `centre`, looking at `target`, with image y along
// the world's −y as far as possible.
Rigid3d LookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target);

// Layout figures measured from the camera centres: linear when they lie on a line (then
// baseline), arc when they lie on a circle (then arc angle and radius).
struct RigGeometry {
  RigLayout layout = RigLayout::kCustom;
  double baseline_mm = 0.0;   // distance between the outermost camera centres
  double arc_deg = 0.0;       // arc layouts: angle between the outermost cameras
  double arc_radius_mm = 0.0;
};
RigGeometry MeasureRigGeometry(const Rig& rig);

// How far the rig stands from `centre` (rig units), seen from above (x–z): for a linear rig
// the distance from `centre` to the line through its cameras, otherwise the mean distance of
// the camera centres. Scaling a rig by observer distance / this puts a linear rig's cameras
// on the observer line (thesis 2.7.2, Figure 2.9).
double RigDistance(const Rig& rig, const Eigen::Vector3d& centre);

// What `lfd rig info --json` prints; keys listed in docs/cli.md.
nlohmann::json RigSummaryJson(const Rig& rig);
std::string RigSummaryText(const Rig& rig);

}  // namespace lfd
