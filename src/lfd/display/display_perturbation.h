#pragma once
// A "true" display for calibration without hardware (docs/calibration.md, issue 15): a design
// whose modules are moved and turned a little, their focal lengths and principal points off,
// and a lens distortion added that only a calibration's cubic warp can absorb — real modules
// are never where the design puts them (thesis 2.2.2). And how far one display's modules are
// from another's where it matters: the pixels at which each module's light reaches the same
// screen points.

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfd/display/display.h"
#include "lfd/util/json.h"

namespace lfd {

struct PerturbationOptions {
  uint32_t seed = 1;
  double position_mm = 3.0;      // σ of each centre coordinate
  double rotation_deg = 0.5;     // σ of the rotation about a random axis through the centre
  double focal_percent = 1.0;    // σ of each focal length (a zoom about the viewport centre)
  double principal_px = 5.0;     // σ of each principal point coordinate
  double distortion_px = 3.0;    // radial distortion at the viewport's corners (uniform in ±), plus a quarter of it in σ of the quadratic terms
  void Check() const;            // InputError unless all are finite and ≥ 0
};

// The design's JSON (`design_json`, as given) with its modules listed as calibrated ones —
// projection, centre and warp each — perturbed with `options`; the rest of the file (screen,
// mirrors, observer, η, comfortable depth, nodes) as it was, the screen's diffusion fixed at
// the design's (the diffuser does not move with the modules).
nlohmann::json PerturbedDisplayJson(const JsonValue& design_json, const Display& design, const PerturbationOptions& options);

struct HitPointError {
  std::vector<double> rms_px;  // per module: RMS over the screen points both see
  double rms_px_all = 0, worst_module_rms_px = 0;
  int worst_module = 0;
};

// For a grid of screen points (z = 0) every `step_mm`, the distance in `reference`'s module
// pixels between where `reference` and `other` have each module's light reach them (direct
// light, warps included). The displays must have the same modules.
HitPointError ScreenHitPointError(const Display& reference, const Display& other, double step_mm = 20.0);

}  // namespace lfd
