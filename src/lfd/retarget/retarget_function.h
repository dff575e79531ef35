#pragma once
// Retargeting functions (thesis 4.4, 4.6.1): from the placed scene's depth range to the
// display's comfortable range, by one of
//   fill      the identity: the scene at the screen-filling scale, depth not fitted (the
//             thesis' "without retargeting");
//   linear    scale and translate the range into the budget;
//   log       display distance from the observer = a + b·log(scene distance), the near and far
//             planes on the display's limits (thesis: y = a + b·log(c + x));
//   adaptive  the spring problem over saliency clusters (spring_solver.h, saliency.h).
// `none` (today's placement: the whole region of interest shrunk until its depth fits) is not
// a function of this kind: it has no placed frame.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfd/display/depth_retarget.h"
#include "lfd/display/display.h"
#include "lfd/retarget/saliency.h"
#include "lfd/retarget/spring_solver.h"
#include "lfd/util/json.h"

namespace lfd {

enum class RetargetMode { kNone, kFill, kLinear, kLog, kAdaptive };

// "none", "fill", "linear", "log", "adaptive"; InputError naming `what` otherwise.
RetargetMode ParseRetargetMode(const std::string& name, const std::string& what);
const char* RetargetModeName(RetargetMode mode);

struct RetargetOptions {
  SaliencyOptions saliency;
  // S_min = min_cluster_fraction · D_d / clusters: a cluster keeps at least this share of its
  // even split of the budget, so nothing is squeezed to nothing (thesis D_cs^min).
  double min_cluster_fraction = 0.25;
  // Adaptive: empty clusters at either end of the range (no surface seen there) keep the
  // linear share of the budget, and the springs share out what linear gives the occupied
  // range. Squeezing the empty ends would only push the content out to the blurry limits.
  bool keep_empty_ends = true;
  // Adaptive: put the saliency-weighted median depth on the screen and solve the spring
  // problem on either side (two exact solves), which places the salient mass where the display
  // is sharpest (s(z) grows with |z|; the median minimises the saliency-weighted Σ|z'| over the
  // screen's position). With both false: the thesis' one problem, both ends of the scene on
  // the budget's ends, wherever the screen falls.
  bool screen_at_saliency_median = true;
  // Knots of the sampled logarithmic mapping (its chord error is below 0.1 mm on lfd72).
  int log_knots = 64;
  // Video: the largest change of any display knot from one frame to the next (mm); 0: none
  // (every frame's function as measured). See RetargetSmoother.
  double max_change_mm_per_frame = 5.0;

  void Check() const;
};
// Keys: the SaliencyOptions and RetargetOptions fields by name; unknown keys refused.
RetargetOptions RetargetOptionsFromJson(const JsonValue& json);

// The scene's placed range and the display's.
struct RetargetRanges {
  double scene_far = 0.0, scene_near = 0.0;      // placed z (mm)
  double display_far = 0.0, display_near = 0.0;  // −back, +front comfortable depth
};
RetargetRanges MakeRetargetRanges(const Display& display, double scene_far, double scene_near);

// The function of `mode` (not kNone). `saliency` is needed by kAdaptive only. When the scene's
// range already fits the budget, every mode is the translation that moves it inside (the
// identity when it is inside).
struct RetargetResult {
  DepthRetarget retarget;
  std::optional<DepthSaliency> saliency;  // adaptive
  std::vector<SpringSolution> springs;    // adaptive (one per side of the screen), unless the scene fits
};
RetargetResult MakeRetarget(RetargetMode mode, const Display& display, const RetargetRanges& ranges,
                            const std::optional<DepthSaliency>& saliency, const RetargetOptions& options);

// `lfd retarget analyze`'s JSON: mode, scene_depth_range, display_depth_range, clusters
// ({scene_from, scene_to, display_from, display_to, saliency} over the even scene clusters,
// saliency 0 without a measurement), the function itself and, when measured, the histogram.
nlohmann::json RetargetAnalysisJson(RetargetMode mode, const RetargetRanges& ranges, const RetargetResult& result,
                                    int clusters);

// Video (the thesis does not address it): a frame's function moves from the previous one
// towards the new target by at most max_change_mm per knot, as the convex blend
// previous + τ·(target − previous) (τ ≤ 1), which keeps every constraint that both satisfy
// (monotone, S_i ≥ S_min, the budget's ends). Functions must share their placed knots.
class RetargetSmoother {
 public:
  explicit RetargetSmoother(double max_change_mm) : max_change_mm_(max_change_mm) {}
  DepthRetarget Next(const DepthRetarget& target);

 private:
  double max_change_mm_;
  std::optional<DepthRetarget> previous_;
};

}  // namespace lfd
