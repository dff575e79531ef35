#pragma once
// Display light rays (thesis 2.2–2.4, DESIGN.md): module pixel → screen point (through the
// side mirrors where the light hits one) → rendering ray from the observer line; and the
// inverse, screen point + eye → the modules whose light reaches that eye.
//
// Mirrors are handled by unfolding: a ray reflected by the mirror at x = ±W/2 continues
// straight in a mirrored copy of the display. Copy k (k = 0 the real display, ±1 one
// reflection off the right/left mirror, ±2 two reflections) covers x in [kW − W/2, kW + W/2];
// folding a point of copy k back is a reflection (odd k) or a translation (even k).

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "lfd/display/display.h"
#include "lfd/geometry/ray.h"

namespace lfd {

// The eyes lfd renders for (display mm): every coordinate finite and within
// ±kMaxEyeCoordinateMm — 100 m, far beyond any viewer of a desk or wall display, yet near
// enough that the tracer's float ray origins keep steps of 1/128 mm there (Embree refuses
// origins beyond ~1.8e18 outright) — and in front of the screen (z > 0). The viewer's
// ?x=&y=&z= parameters and every library call that takes an eye use this rule.
constexpr double kMaxEyeCoordinateMm = 1e5;
// Throws InputError naming the eye when it breaks that rule.
void CheckEyePosition(const Eigen::Vector3d& eye_mm);

// Light of one module pixel arriving at the screen.
struct ScreenHit {
  Eigen::Vector3d point;    // S, on the screen plane z = 0
  Eigen::Vector3d emitter;  // E: the module centre, mirrored once per reflection
  int fold = 0;             // the display copy the unfolded ray lands in (see above)
  // The emitted light leaves S along (S − E) normalised.
  Eigen::Vector3d EmittedDirection() const { return (point - emitter).normalized(); }
};

// Mirrors more than this many reflections deep are not followed (the light is lost).
constexpr int kMaxMirrorFolds = 2;

// Folds the x of a point in display copy `fold` back into the real display.
double FoldX(double x_unfolded, int fold, double screen_width_mm);
// Inverse of FoldX: the x in copy `fold` whose folded position is x.
double UnfoldX(double x, int fold, double screen_width_mm);

// Where module `module`'s light at framebuffer position `pixel` lands on the screen; nullopt
// when it misses the screen (above, below, beyond the mirrors or outside them when there are
// none).
std::optional<ScreenHit> TraceModulePixel(const Display& display, int module,
                                          const Eigen::Vector2d& pixel);

// The rendering ray of a screen hit: origin O on the observer line (DESIGN.md),
//   O = ((1−η)·V_x + η·(E_x + (S_x − E_x)·(V_z − E_z)/(S_z − E_z)), V_y, V_z),
// unit direction from O through S and on behind the screen. The pixel shows what lies first
// on it, in front of or behind the screen.
Ray RenderingRay(const Display& display, const ScreenHit& hit);
std::optional<Ray> RenderingRayOfPixel(const Display& display, int module,
                                       const Eigen::Vector2d& pixel);

// The rendering rays of pixels (u + ½, v + ½), u in [u_begin, u_end), of one module row: the
// hot-loop form of RenderingRayOfPixel (same results). Writes the rays of the pixels whose
// light reaches the screen to `rays` and their u to `columns`; returns how many. `within`
// moves the sample inside each pixel (u + within.x, v + within.y): the supersampled renders.
int RenderingRaysOfRow(const Display& display, int module, int v, int u_begin, int u_end, Ray* rays,
                       int* columns, const Eigen::Vector2d& within = Eigen::Vector2d(0.5, 0.5));

// The polyline the light of a module pixel follows from the module to the screen, with one
// point per mirror reflection (for plots and tests).
std::vector<Eigen::Vector3d> LightPath(const Display& display, int module,
                                       const Eigen::Vector2d& pixel);

// A module (real or mirrored) whose light reaches a screen point.
struct ModuleSample {
  int module = 0;
  int fold = 0;
  Eigen::Vector2d pixel;    // the framebuffer position that lights the screen point
  Eigen::Vector3d emitter;  // the (possibly mirrored) module centre
  // Signed horizontal angle (radians, x–z plane) from the emitted ray to the direction from
  // the screen point to the eye: 0 when the ray passes through the eye.
  double angle_rad = 0.0;
};

// The modules whose light reaches `screen_point` (z = 0, on the screen), nearest to the eye
// first (by |angle_rad|), at most max_count of them. Empty when no module lights the point.
std::vector<ModuleSample> ModulesReachingEye(const Display& display,
                                             const Eigen::Vector3d& screen_point,
                                             const Eigen::Vector3d& eye, int max_count);

}  // namespace lfd
