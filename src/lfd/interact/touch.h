#pragma once
// Direct touch (thesis 5.4): a fingertip touches a target when it stays inside the target's
// sphere of confusion — the radius the display cannot resolve at the target's depth, half of
// s(z) (thesis eq. 2.1) — widened by a margin, for a dwell time. Short tracking dropouts
// (thesis 8.2) do not break a dwell; longer ones do.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "lfd/display/display.h"

namespace lfd {

struct TouchOptions {
  double margin_mm = 15.0;            // added to the sphere of confusion (thesis 5.4.1)
  double dwell_s = 0.5;               // inside this long is a touch
  double dropout_tolerance_s = 0.1;   // frames without a fingertip this long keep the dwell
  void Check() const;
};

class TouchDetector {
 public:
  // targets: centres in display mm.
  TouchDetector(const Display& display, std::vector<Eigen::Vector3d> targets, const TouchOptions& options = {});
  // One tracking frame at time t (seconds, increasing): the fingertip in display mm, or none
  // (no hand). The index of the target touched at this frame (once per dwell), else nullopt.
  std::optional<int> Update(double t, const std::optional<Eigen::Vector3d>& fingertip);
  double Radius(int target) const { return radius_[static_cast<size_t>(target)]; }

 private:
  std::vector<Eigen::Vector3d> targets_;
  std::vector<double> radius_;
  TouchOptions options_;
  std::optional<int> current_;
  double entered_ = 0.0, last_seen_ = 0.0, last_t_ = -1e300;
  bool reported_ = false;
};

}  // namespace lfd
