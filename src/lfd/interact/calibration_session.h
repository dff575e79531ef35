#pragma once
// The Leap-to-display calibration from a recorded session (thesis 5.4.1): the user touches
// the ten markers in order (InteractionVolume::Markers) and holds each; the session's dwells
// — stretches where the fingertip stays still — are the markers' samples.

#include <vector>

#include <Eigen/Core>

#include "lfd/interact/leap_calibration.h"
#include "lfd/interact/leap_frame.h"
#include "lfd/interact/synthetic_hands.h"

namespace lfd {

struct DwellOptions {
  double still_mm = 8.0;        // a dwell's fingertip stays within this of the dwell's mean
  double min_s = 0.6;           // and for at least this long
  int max_outlier_frames = 3;   // this many samples in a row beyond still_mm (false positions) are left out, not the end
  void Check() const;
};

// The fingertip's dwells in Leap coordinates, in order.
std::vector<std::vector<Eigen::Vector3d>> FindDwells(const std::vector<LeapFrame>& frames, const DwellOptions& options = {});

// The ten markers' dwells (the ten longest, in order, when the user paused elsewhere too),
// fitted by CalibrateLeap. InputError saying how many dwells there were when fewer than ten.
LeapCalibration CalibrateFromRecording(const std::vector<LeapFrame>& frames, const InteractionVolume& volume,
                                       const DwellOptions& dwell = {}, const LeapCalibrationOptions& options = {});

// A simulated session: the hand's index tip moved to each marker in turn through the inverse
// of `display_from_leap` (0.6 s a move), held `dwell_s`, with the device's noise and anomalies.
std::vector<LeapFrame> SimulateCalibrationSession(const InteractionVolume& volume, const Affine34& display_from_leap, double dwell_s,
                                                  const SyntheticHandOptions& hands);

}  // namespace lfd
