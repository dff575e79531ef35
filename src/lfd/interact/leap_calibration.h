#pragma once
// The Leap-to-display calibration (thesis 5.4.1): the user touches markers shown at the eight
// corners of the interaction volume and the centroids of its two boundary planes; each
// marker's dwell of fingertip samples is reduced robustly (tremor, outliers), and the affine
// display_from_leap is fitted by least squares with outlier markers rejected (OpenCV
// estimateAffine3D's RANSAC, then a least-squares refit on the inliers). Its error is measured
// over a 20×20×20 grid of the volume.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "lfd/display/display.h"
#include "lfd/util/json.h"

namespace lfd {

// The volume hands work in, in display mm: the screen's extent, from the screen plane (z = 0)
// to the reachable boundary plane in front, inside the comfortable depth.
struct InteractionVolume {
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  static InteractionVolume OfDisplay(const Display& display);
  // The ten calibration markers: eight corners, then the centroids of the z = min and z = max planes.
  std::vector<Eigen::Vector3d> Markers() const;
};

struct LeapCalibrationOptions {
  double marker_outlier_mm = 10.0;  // a marker further than this from the fitted affine is rejected
  double ransac_confidence = 0.999;
  double sample_trim_mads = 3.0;    // a marker's samples beyond this many MADs from their median are dropped
  void Check() const;
};

using Affine34 = Eigen::Matrix<double, 3, 4>;

struct LeapCalibration {
  Affine34 display_from_leap = Affine34::Zero();
  std::vector<bool> inliers;           // per marker
  std::vector<double> residuals_mm;    // per marker, after the fit
  Eigen::Vector3d Apply(const Eigen::Vector3d& leap) const {
    return display_from_leap.leftCols<3>() * leap + display_from_leap.col(3);
  }
  nlohmann::json ToJson() const;
  // InputError naming the field.
  static LeapCalibration FromJson(const JsonValue& json);
};

// A marker's position from its dwell of samples: the per-axis median, then the mean of the
// samples within `trim_mads` median absolute deviations of it. InputError when empty.
Eigen::Vector3d RobustMarkerPosition(const std::vector<Eigen::Vector3d>& samples, double trim_mads);

// markers: display positions; samples[k]: the Leap fingertip samples at marker k. InputError
// when there are fewer than 4 markers with samples or fewer than 4 inliers.
LeapCalibration CalibrateLeap(const std::vector<Eigen::Vector3d>& display_markers,
                              const std::vector<std::vector<Eigen::Vector3d>>& samples,
                              const LeapCalibrationOptions& options = {});

struct VolumeError {
  double rms_mm = 0.0, max_mm = 0.0;
};
// |a(p) − b(p)| over an n×n×n grid of the volume, p in Leap coordinates mapped by b's inverse
// (b is the reference: the true display_from_leap).
VolumeError CompareOverVolume(const Affine34& estimated, const Affine34& truth, const InteractionVolume& volume, int n = 20);

// A simulated calibration session (thesis 5.4.1's procedure without a person): a random
// display_from_leap (rotation, scale 0.9–1.1, the device ~250 mm below and in front of the
// screen), each marker's dwell of `samples` fingertip samples with Gaussian tremor of
// `tremor_mm` per axis, and `outlier_markers` markers touched `outlier_mm` away; fitted and
// compared with the truth over the volume. Deterministic in `seed`.
struct SimulatedCalibration {
  Affine34 truth = Affine34::Zero();
  LeapCalibration fitted;
  VolumeError error;
};
SimulatedCalibration SimulateCalibration(const InteractionVolume& volume, int samples, double tremor_mm,
                                         int outlier_markers, double outlier_mm, uint64_t seed,
                                         const LeapCalibrationOptions& options = {});

}  // namespace lfd
