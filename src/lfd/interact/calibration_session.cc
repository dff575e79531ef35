#include "lfd/interact/calibration_session.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/LU>

#include "lfd/util/error.h"

namespace lfd {

void DwellOptions::Check() const {
  LFD_REQUIRE(std::isfinite(still_mm) && still_mm > 0, "dwells: still_mm {} must be > 0", still_mm);
  LFD_REQUIRE(std::isfinite(min_s) && min_s > 0, "dwells: min_s {} must be > 0", min_s);
  LFD_REQUIRE(max_outlier_frames >= 0, "dwells: max_outlier_frames {} must be ≥ 0", max_outlier_frames);
}

std::vector<std::vector<Eigen::Vector3d>> FindDwells(const std::vector<LeapFrame>& frames, const DwellOptions& o) {
  o.Check();
  std::vector<std::vector<Eigen::Vector3d>> dwells;
  std::vector<Eigen::Vector3d> run;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double start = 0, last = 0;
  int outliers = 0;
  const auto close = [&] {
    if (!run.empty() && last - start >= o.min_s) dwells.push_back(run);
    run.clear();
    sum.setZero();
    outliers = 0;
  };
  for (const LeapFrame& f : frames) {
    const std::optional<Eigen::Vector3d> tip = IndexFingertip(f);
    if (!tip || !tip->allFinite()) continue;
    const double t = f.timestamp_us * 1e-6;
    if (!run.empty() && (*tip - sum / static_cast<double>(run.size())).norm() > o.still_mm) {
      if (++outliers <= o.max_outlier_frames) continue;  // a far-off false position, or the hand leaving
      close();
    }
    if (run.empty()) start = t;
    outliers = 0;
    run.push_back(*tip);
    sum += *tip;
    last = t;
  }
  close();
  return dwells;
}

LeapCalibration CalibrateFromRecording(const std::vector<LeapFrame>& frames, const InteractionVolume& volume, const DwellOptions& dwell,
                                       const LeapCalibrationOptions& options) {
  const std::vector<Eigen::Vector3d> markers = volume.Markers();
  std::vector<std::vector<Eigen::Vector3d>> dwells = FindDwells(frames, dwell);
  LFD_REQUIRE(dwells.size() >= markers.size(),
              "calibration session: {} dwells of the fingertip (still within {} mm for {} s); expected one at each of the {} markers",
              dwells.size(), dwell.still_mm, dwell.min_s, markers.size());
  if (dwells.size() > markers.size()) {
    // The longest ones, kept in their order.
    std::vector<size_t> order(dwells.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return dwells[a].size() > dwells[b].size(); });
    order.resize(markers.size());
    std::sort(order.begin(), order.end());
    std::vector<std::vector<Eigen::Vector3d>> kept;
    for (const size_t i : order) kept.push_back(std::move(dwells[i]));
    dwells = std::move(kept);
  }
  return CalibrateLeap(markers, dwells, options);
}

std::vector<LeapFrame> SimulateCalibrationSession(const InteractionVolume& volume, const Affine34& display_from_leap, double dwell_s,
                                                  const SyntheticHandOptions& hands) {
  LFD_REQUIRE(std::isfinite(dwell_s) && dwell_s > 0, "calibration session: dwell_s {} must be > 0", dwell_s);
  const Eigen::Matrix3d leap_from_display = display_from_leap.leftCols<3>().inverse();
  HandScript script;
  double t = 0;
  for (const Eigen::Vector3d& marker : volume.Markers()) {
    HandKey k;
    // The synthetic hand's index tip is 80 mm along its direction (0, 0, −1).
    k.palm = leap_from_display * (marker - display_from_leap.col(3)) + Eigen::Vector3d(0, 0, 80);
    k.t = t + 0.6;
    script.keys.push_back(k);
    k.t = t + 0.6 + dwell_s;
    script.keys.push_back(k);
    t += 0.6 + dwell_s;
  }
  return SynthesizeHands({script}, hands);
}

}  // namespace lfd
