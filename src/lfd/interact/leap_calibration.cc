#include "lfd/interact/leap_calibration.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "lfd/util/error.h"

namespace lfd {

InteractionVolume InteractionVolume::OfDisplay(const Display& d) {
  InteractionVolume v;
  v.min = {-d.screen_width_mm() / 2, -d.screen_height_mm() / 2, 0.0};
  v.max = {d.screen_width_mm() / 2, d.screen_height_mm() / 2, d.comfortable_front_mm()};
  return v;
}

std::vector<Eigen::Vector3d> InteractionVolume::Markers() const {
  std::vector<Eigen::Vector3d> m;
  for (int k = 0; k < 8; ++k) {
    m.emplace_back(k & 1 ? max.x() : min.x(), k & 2 ? max.y() : min.y(), k & 4 ? max.z() : min.z());
  }
  const Eigen::Vector3d c = (min + max) / 2;
  m.emplace_back(c.x(), c.y(), min.z());
  m.emplace_back(c.x(), c.y(), max.z());
  return m;
}

void LeapCalibrationOptions::Check() const {
  LFD_REQUIRE(std::isfinite(marker_outlier_mm) && marker_outlier_mm > 0, "calibration: marker_outlier_mm {} must be > 0",
              marker_outlier_mm);
  LFD_REQUIRE(ransac_confidence > 0 && ransac_confidence < 1, "calibration: ransac_confidence {} must be within (0, 1)",
              ransac_confidence);
  LFD_REQUIRE(std::isfinite(sample_trim_mads) && sample_trim_mads > 0, "calibration: sample_trim_mads {} must be > 0",
              sample_trim_mads);
}

Eigen::Vector3d RobustMarkerPosition(const std::vector<Eigen::Vector3d>& samples, double trim_mads) {
  LFD_REQUIRE(!samples.empty(), "calibration: a marker without samples; expected at least one");
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    const double hi = v[v.size() / 2];
    if (v.size() % 2) return hi;
    return (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2))) / 2;
  };
  Eigen::Vector3d med, mad;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> x;
    for (const Eigen::Vector3d& s : samples) x.push_back(s[a]);
    med[a] = median(x);
    for (double& xi : x) xi = std::fabs(xi - med[a]);
    mad[a] = median(x);
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int kept = 0;
  for (const Eigen::Vector3d& s : samples) {
    bool in = true;
    // 1.4826·MAD estimates σ for Gaussian tremor; a floor of 0.05 mm keeps identical samples in.
    for (int a = 0; a < 3; ++a) in = in && std::fabs(s[a] - med[a]) <= trim_mads * std::max(1.4826 * mad[a], 0.05);
    if (!in) continue;
    sum += s;
    ++kept;
  }
  return kept > 0 ? Eigen::Vector3d(sum / kept) : med;
}

namespace {

Affine34 LeastSquares(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(from.size()), 4);
  Eigen::MatrixXd b(static_cast<Eigen::Index>(from.size()), 3);
  for (size_t i = 0; i < from.size(); ++i) {
    a.row(static_cast<Eigen::Index>(i)) << from[i].x(), from[i].y(), from[i].z(), 1.0;
    b.row(static_cast<Eigen::Index>(i)) = to[i].transpose();
  }
  const Eigen::MatrixXd x = a.colPivHouseholderQr().solve(b);  // 4 × 3
  return x.transpose();
}

}  // namespace

LeapCalibration CalibrateLeap(const std::vector<Eigen::Vector3d>& markers,
                              const std::vector<std::vector<Eigen::Vector3d>>& samples, const LeapCalibrationOptions& o) {
  o.Check();
  LFD_REQUIRE(markers.size() == samples.size(), "calibration: {} markers and {} sample sets; expected one set per marker",
              markers.size(), samples.size());
  std::vector<Eigen::Vector3d> leap, display;
  std::vector<size_t> index;
  for (size_t k = 0; k < markers.size(); ++k) {
    if (samples[k].empty()) continue;
    leap.push_back(RobustMarkerPosition(samples[k], o.sample_trim_mads));
    display.push_back(markers[k]);
    index.push_back(k);
  }
  LFD_REQUIRE(leap.size() >= 4, "calibration: {} markers with samples, an affine needs at least 4", leap.size());
  std::vector<cv::Point3d> src, dst;
  for (size_t i = 0; i < leap.size(); ++i) {
    src.emplace_back(leap[i].x(), leap[i].y(), leap[i].z());
    dst.emplace_back(display[i].x(), display[i].y(), display[i].z());
  }
  cv::Mat model;
  std::vector<uchar> in;
  const int found = cv::estimateAffine3D(src, dst, model, in, o.marker_outlier_mm, o.ransac_confidence);
  std::vector<Eigen::Vector3d> in_leap, in_display;
  for (size_t i = 0; i < leap.size(); ++i) {
    if (found && in[i]) {
      in_leap.push_back(leap[i]);
      in_display.push_back(display[i]);
    }
  }
  LFD_REQUIRE(in_leap.size() >= 4, "calibration: {} of {} markers fit one affine within {} mm; at least 4 must",
              in_leap.size(), leap.size(), o.marker_outlier_mm);
  LeapCalibration c;
  c.display_from_leap = LeastSquares(in_leap, in_display);
  c.inliers.assign(markers.size(), false);
  c.residuals_mm.assign(markers.size(), std::nan(""));
  for (size_t i = 0; i < leap.size(); ++i) {
    const double r = (c.Apply(leap[i]) - display[i]).norm();
    c.residuals_mm[index[i]] = r;
    c.inliers[index[i]] = r <= o.marker_outlier_mm;
  }
  return c;
}

VolumeError CompareOverVolume(const Affine34& estimated, const Affine34& truth, const InteractionVolume& v, int n) {
  LFD_REQUIRE(n >= 2, "calibration: a grid of {} points per side; expected at least 2", n);
  const Eigen::Matrix3d a = truth.leftCols<3>();
  const Eigen::Matrix3d a_inv = a.inverse();
  VolumeError e;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d t(i / (n - 1.0), j / (n - 1.0), k / (n - 1.0));
        const Eigen::Vector3d p = v.min + t.cwiseProduct(v.max - v.min);  // display
        const Eigen::Vector3d leap = a_inv * (p - truth.col(3));
        const double d = (estimated.leftCols<3>() * leap + estimated.col(3) - p).norm();
        sum += d * d;
        e.max_mm = std::max(e.max_mm, d);
      }
    }
  }
  e.rms_mm = std::sqrt(sum / (static_cast<double>(n) * n * n));
  return e;
}

SimulatedCalibration SimulateCalibration(const InteractionVolume& v, int samples, double tremor_mm, int outlier_markers,
                                         double outlier_mm, uint64_t seed, const LeapCalibrationOptions& o) {
  LFD_REQUIRE(samples >= 1 && tremor_mm >= 0 && outlier_markers >= 0, "calibration simulation: {} samples, {} mm tremor, {} outliers; expected ≥ 1 sample, tremor and outliers ≥ 0",
              samples, tremor_mm, outlier_markers);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  // The Leap's frame: y up, z towards the user, the device below the screen's front edge.
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::Vector4d(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized());
  const double scale = 0.9 + 0.2 * uni(rng);
  const Eigen::Matrix3d a = scale * q.toRotationMatrix();
  const Eigen::Vector3d t(100 * (uni(rng) - 0.5), -250 + 50 * uni(rng), 100 + 100 * uni(rng));
  SimulatedCalibration s;
  s.truth.leftCols<3>() = a;
  s.truth.col(3) = t;
  const Eigen::Matrix3d a_inv = a.inverse();
  const std::vector<Eigen::Vector3d> markers = v.Markers();
  std::vector<std::vector<Eigen::Vector3d>> dwell(markers.size());
  for (size_t k = 0; k < markers.size(); ++k) {
    Eigen::Vector3d touched = markers[k];
    if (static_cast<int>(k) < outlier_markers) {  // the user touched somewhere else
      touched += outlier_mm * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    }
    const Eigen::Vector3d leap = a_inv * (touched - t);
    for (int i = 0; i < samples; ++i) dwell[k].push_back(leap + tremor_mm * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)));
  }
  s.fitted = CalibrateLeap(markers, dwell, o);
  s.error = CompareOverVolume(s.fitted.display_from_leap, s.truth, v);
  return s;
}

nlohmann::json LeapCalibration::ToJson() const {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({display_from_leap(r, 0), display_from_leap(r, 1), display_from_leap(r, 2), display_from_leap(r, 3)});
  nlohmann::json res = nlohmann::json::array();
  for (size_t k = 0; k < residuals_mm.size(); ++k) {
    res.push_back({{"marker", k}, {"inlier", static_cast<bool>(inliers[k])},
                   {"residual_mm", std::isfinite(residuals_mm[k]) ? nlohmann::json(residuals_mm[k]) : nlohmann::json(nullptr)}});
  }
  return {{"format", "lfd-leap-calibration"}, {"version", 1}, {"display_from_leap", rows}, {"markers", res}};
}

LeapCalibration LeapCalibration::FromJson(const JsonValue& j) {
  j.ExpectOnlyKeys({"format", "version", "display_from_leap", "markers"});
  if (!j.Has("format") || j.Get("format").AsString() != "lfd-leap-calibration") {
    j.FailMessage("not an lfd Leap calibration (expected \"format\": \"lfd-leap-calibration\")");
  }
  if (j.Get("version").AsInt() != 1) j.Get("version").Fail("version 1");
  LeapCalibration c;
  const JsonValue rows = j.Get("display_from_leap");
  if (rows.Size() != 3) rows.Fail("3 rows of 4 numbers");
  for (int r = 0; r < 3; ++r) {
    const auto row = rows.At(static_cast<size_t>(r)).AsDoubleArray<4>();
    for (int k = 0; k < 4; ++k) c.display_from_leap(r, k) = row[static_cast<size_t>(k)];
  }
  if (std::fabs(c.display_from_leap.leftCols<3>().determinant()) < 1e-9) rows.Fail("an invertible affine");
  return c;
}

}  // namespace lfd
