#include "lfd/display/display_perturbation.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "lfd/util/error.h"

namespace lfd {

void PerturbationOptions::Check() const {
  for (const auto& [name, v] : {std::pair<const char*, double>{"position_mm", position_mm}, {"rotation_deg", rotation_deg},
                                {"focal_percent", focal_percent}, {"principal_px", principal_px}, {"distortion_px", distortion_px}}) {
    LFD_REQUIRE(std::isfinite(v) && v >= 0, "perturbation: {} is {}; expected a finite value ≥ 0", name, v);
  }
  LFD_REQUIRE(rotation_deg <= 10 && focal_percent <= 20 && distortion_px <= 50,
              "perturbation: rotation {}°, focal {}%, distortion {} px; expected at most 10°, 20% and 50 px (a display, not a wreck)",
              rotation_deg, focal_percent, distortion_px);
}

nlohmann::json PerturbedDisplayJson(const JsonValue& design_json, const Display& design, const PerturbationOptions& o) {
  o.Check();
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  nlohmann::json out = design_json.raw();
  nlohmann::json list = nlohmann::json::array();
  for (int i = 0; i < design.num_modules(); ++i) {
    const ModuleProjection& m = design.module(i);
    const int w = m.width(), h = m.height();
    const Eigen::Matrix3d left = m.pixel_from_display().leftCols<3>();
    // Centre moved; the module turned about it (in the display frame); zoomed about the
    // viewport centre and its principal point shifted (on the pixel side).
    const Eigen::Vector3d centre = m.centre() + o.position_mm * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
    axis = axis.norm() > 0 ? axis.normalized() : Eigen::Vector3d::UnitY();
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(o.rotation_deg * normal(rng) * M_PI / 180, axis).toRotationMatrix();
    const double fx = 1 + o.focal_percent / 100 * normal(rng), fy = 1 + o.focal_percent / 100 * normal(rng);
    const Eigen::Vector2d shift(o.principal_px * normal(rng), o.principal_px * normal(rng));
    Eigen::Matrix3d zoom;
    zoom << fx, 0, (1 - fx) * w / 2 + shift.x(), 0, fy, (1 - fy) * h / 2 + shift.y(), 0, 0, 1;
    const Eigen::Matrix3d new_left = zoom * left * turn.transpose();
    Eigen::Matrix<double, 3, 4> projection;
    projection << new_left, -new_left * centre;
    projection /= projection.row(2).head<3>().norm();
    // Radial distortion (x³ + xy², x²y + y³ reach ±2a at the corners) and a little of the
    // quadratic terms; halved until the warp cannot fold over.
    CubicWarp warp;
    double a = 0.5 * o.distortion_px * uniform(rng);
    std::array<double, 6> quadratic{};
    for (double& q : quadratic) q = 0.25 * o.distortion_px * normal(rng);
    for (int attempt = 0; attempt < 8; ++attempt) {
      warp = CubicWarp{};
      warp.du[6] = warp.du[8] = a;
      warp.dv[7] = warp.dv[9] = a;
      for (int k = 0; k < 3; ++k) {
        warp.du[static_cast<size_t>(3 + k)] = quadratic[static_cast<size_t>(k)];
        warp.dv[static_cast<size_t>(3 + k)] = quadratic[static_cast<size_t>(3 + k)];
      }
      if (warp.MinJacobianDeterminant(w, h) > 0.5) break;
      a /= 2;
      for (double& q : quadratic) q /= 2;
    }
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rows.push_back({projection(r, 0), projection(r, 1), projection(r, 2), projection(r, 3)});
    list.push_back({{"resolution", {w, h}},
                    {"projection", rows},
                    {"centre_mm", {centre.x(), centre.y(), centre.z()}},
                    {"warp", {{"u", warp.du}, {"v", warp.dv}}}});
  }
  out["modules"] = {{"list", list}};
  out["name"] = design.name() + "-perturbed-" + std::to_string(o.seed);
  out["description"] = "lfd display perturb " + design.name() + " --seed " + std::to_string(o.seed) +
                       ": modules moved, turned, zoomed and distorted (a true display to calibrate against)";
  out["screen"]["horizontal_diffusion_deg"] = design.horizontal_diffusion_deg();
  return out;
}

HitPointError ScreenHitPointError(const Display& reference, const Display& other, double step_mm) {
  LFD_REQUIRE(reference.num_modules() == other.num_modules(), "hit points: {} has {} modules, {} has {}", reference.name(),
              reference.num_modules(), other.name(), other.num_modules());
  LFD_REQUIRE(step_mm > 0, "hit points: step {} mm; expected > 0", step_mm);
  HitPointError e;
  double sum_all = 0;
  int64_t n_all = 0;
  const double hw = reference.screen_width_mm() / 2, hh = reference.screen_height_mm() / 2;
  for (int m = 0; m < reference.num_modules(); ++m) {
    const ModuleProjection& a = reference.module(m);
    const ModuleProjection& b = other.module(m);
    double sum = 0;
    int64_t n = 0;
    for (double y = -hh + step_mm / 2; y < hh; y += step_mm) {
      for (double x = -hw + step_mm / 2; x < hw; x += step_mm) {
        const auto pa = a.Project(Eigen::Vector3d(x, y, 0)), pb = b.Project(Eigen::Vector3d(x, y, 0));
        if (!pa || !pb || !a.InViewport(*pa) || !b.InViewport(*pb)) continue;
        sum += (*pa - *pb).squaredNorm();
        ++n;
      }
    }
    const double rms = n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
    e.rms_px.push_back(rms);
    if (rms > e.worst_module_rms_px) {
      e.worst_module_rms_px = rms;
      e.worst_module = m;
    }
    sum_all += sum;
    n_all += n;
  }
  e.rms_px_all = n_all > 0 ? std::sqrt(sum_all / static_cast<double>(n_all)) : 0.0;
  return e;
}

}  // namespace lfd
