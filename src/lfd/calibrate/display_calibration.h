#pragma once
// Display geometry calibration from photographs (thesis 2.2.2; docs/calibration.md): for each
// module, the photograph of its mirror-detection pattern says whether a side mirror sends part
// of its light back onto the screen (and which), and the photograph of its checkerboard gives
// corners whose screen positions — the camera's rays through them meet the screen plane — and
// module pixels fit the module's projection (its centre known: "projector positions are
// assumed to be known") and then the cubic warp of what remains. Outlier corners are
// rejected; a module that cannot be calibrated keeps its design projection and is named.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "lfd/calibrate/calibration_patterns.h"
#include "lfd/capture/camera.h"
#include "lfd/display/cubic_warp.h"
#include "lfd/display/display.h"
#include "lfd/util/json.h"

namespace lfd {

// photos.json: which module and pattern each photograph shows, and the camera that took them.
struct CalibrationPhoto {
  int module = 0;
  std::string pattern;  // "checkerboard" or "mirror"
  std::string file;     // relative to the folder
  CheckerboardLayout board;  // checkerboards: the board the module showed
};

struct PhotoManifest {
  std::string design;  // the display the patterns were made for (a preset or file)
  std::string camera;  // a rig JSON (unit mm, world = display frame), relative to the folder; its first camera
  std::vector<CalibrationPhoto> photos;

  nlohmann::json ToJson() const;
  static PhotoManifest FromJson(const JsonValue& j);  // InputError naming the field
};

struct CalibrationOptions {
  double outlier_px = 2.0;       // a corner this far (or 3 RMS, if more) from the fit is dropped, and the fit redone
  int min_corners = 20;          // fewer found (or left): the module falls back to the design
  bool fit_warp = true;          // the cubic warp after the projection
  void Check() const;
};

struct ModuleCalibration {
  int module = 0;
  bool calibrated = false;
  std::string why;  // when it fell back to the design: the photo and what went wrong
  int corners = 0, outliers = 0;
  double rms_projection_px = 0;  // corner residual with the projection alone
  double rms_px = 0;             // with the warp (what the display JSON holds)
  bool mirrored_left = false, mirrored_right = false;
  Eigen::Matrix<double, 3, 4> projection = Eigen::Matrix<double, 3, 4>::Zero();
  CubicWarp warp;
};

struct DisplayCalibrationResult {
  std::vector<ModuleCalibration> modules;
  // The design's JSON with every module listed (calibrated or, where it fell back, its design
  // projection) and a "calibration" record: per module its residuals, corners, mirrors, and
  // which fell back and why.
  nlohmann::json DisplayJson(const JsonValue& design_json, const Display& design) const;
};

// The photographs in `folder` (photos.json) against `design`. Never throws for one module's
// bad photo: that module falls back, with the reason.
DisplayCalibrationResult CalibrateDisplay(const Display& design, const Camera& camera, const PhotoManifest& manifest,
                                          const std::filesystem::path& folder, const CalibrationOptions& options);

// The fit itself, for tests: screen points (z = 0) and the module pixels that lit them.
ModuleCalibration FitModule(const Display& design, int module, const std::vector<Eigen::Vector2d>& screen,
                            const std::vector<Eigen::Vector2d>& pixels, const CalibrationOptions& options);

// A photograph's brightness along the screen's horizontal centre line (median of a band of
// rows), every 2 mm from the left edge to the right.
std::vector<double> ScreenProfile(const cv::Mat& photo, const Camera& camera, const Display& design);
// Which side mirrors send a module's light back onto the screen, from its mirror-pattern
// photograph's profile against a flat field — the brightest of the photographs of modules
// whose light, by the design, all lands directly — at the same screen points, under the same
// vignetting: where the light arrives twice (directly and reflected) the ratio is ~2; and a
// reflected strip too narrow for that (lfd72's flat field misses the outer 14 mm) shows as the
// module's light reaching the screen's edge, which it only does on its way into the mirror.
std::pair<bool, bool> DetectMirrors(const std::vector<double>& profile, const std::vector<double>& flat_field);
// Which side mirrors a display's geometry sends module m's light to (and back onto the screen):
// some viewport column's ray, at the middle row, meets the screen plane beyond that side.
std::pair<bool, bool> MirroredSides(const Display& display, int m);
// True when all of module m's columns land directly by the design (a flat-field module).
bool AllLightDirect(const Display& design, int m);

}  // namespace lfd
