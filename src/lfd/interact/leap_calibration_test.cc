#include "lfd/interact/leap_calibration.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lfd/display/display_json.h"
#include "lfd/interact/calibration_session.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

InteractionVolume DeskVolume() { return InteractionVolume::OfDisplay(LoadDisplayPreset("desk")); }

TEST(LeapCalibration, TheVolumesTenMarkers) {
  const InteractionVolume v = DeskVolume();
  EXPECT_GT(v.max.z(), 0.0);
  const auto m = v.Markers();
  ASSERT_EQ(m.size(), 10u);
  EXPECT_EQ(m[0], v.min);
  EXPECT_EQ(m[7], v.max);
  EXPECT_NEAR(m[8].z(), v.min.z(), 1e-12);
  EXPECT_NEAR(m[9].x(), (v.min.x() + v.max.x()) / 2, 1e-12);
}

// The issue's bar: a random known affine, 1 mm tremor, one outlier marker → ≤ 1 mm RMS over
// the volume, for every one of 20 random sessions (20 samples a marker).
TEST(LeapCalibration, RecoversAKnownAffineDespiteTremorAndAnOutlierMarker) {
  const InteractionVolume v = DeskVolume();
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const SimulatedCalibration s = SimulateCalibration(v, 20, 1.0, 1, 40.0, seed);
    EXPECT_LE(s.error.rms_mm, 1.0) << "seed " << seed;
    EXPECT_FALSE(s.fitted.inliers[0]) << "seed " << seed << ": the outlier marker kept";
    for (size_t k = 1; k < 10; ++k) EXPECT_TRUE(s.fitted.inliers[k]) << "seed " << seed << " marker " << k;
  }
  // Noise-free: exact.
  const SimulatedCalibration exact = SimulateCalibration(v, 1, 0.0, 0, 0.0, 7);
  EXPECT_LT(exact.error.max_mm, 1e-6);
  // More samples, less error (means over 20 sessions).
  auto mean_rms = [&](int samples) {
    double sum = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) sum += SimulateCalibration(v, samples, 1.0, 1, 40.0, seed).error.rms_mm;
    return sum / 20;
  };
  EXPECT_GT(mean_rms(2), mean_rms(50));
}

TEST(LeapCalibration, RobustMarkersAndBadInputs) {
  std::vector<Eigen::Vector3d> s(9, Eigen::Vector3d(1, 2, 3));
  s.push_back({500, 2, 3});  // a far-off false position (thesis 8.2)
  EXPECT_LT((RobustMarkerPosition(s, 3.0) - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_THROW(RobustMarkerPosition({}, 3.0), InputError);
  const auto markers = DeskVolume().Markers();
  std::vector<std::vector<Eigen::Vector3d>> few(markers.size());
  few[0] = {Eigen::Vector3d::Zero()};
  EXPECT_THROW(CalibrateLeap(markers, few), InputError);
  LeapCalibrationOptions bad;
  bad.marker_outlier_mm = -1;
  EXPECT_THROW(bad.Check(), InputError);
  // JSON round trip, and broken files named.
  const SimulatedCalibration s1 = SimulateCalibration(DeskVolume(), 5, 1.0, 0, 0.0, 3);
  const LeapCalibration back =
      LeapCalibration::FromJson(JsonValue::Parse(s1.fitted.ToJson().dump(), "calibration.json"));
  EXPECT_LT((back.display_from_leap - s1.fitted.display_from_leap).norm(), 1e-9);
  EXPECT_THROW(LeapCalibration::FromJson(JsonValue::Parse(R"({"format": "lfd-leap-calibration", "version": 1,
      "display_from_leap": [[0,0,0,0],[0,0,0,0],[0,0,0,0]]})", "c.json")), InputError);
  EXPECT_THROW(LeapCalibration::FromJson(JsonValue::Parse(R"({"format": "other"})", "c.json")), InputError);
}

}  // namespace
}  // namespace lfd

namespace lfd {
namespace {

// A recorded calibration session: ten dwells found among moves, tremor and false positions,
// and the affine recovered to well under a millimetre over the volume.
TEST(LeapCalibration, FromARecordedSessionOfDwells) {
  const InteractionVolume v = InteractionVolume::OfDisplay(LoadDisplayPreset("desk"));
  const SimulatedCalibration truth = SimulateCalibration(v, 1, 0.0, 0, 0.0, 5);  // only its random truth is used
  SyntheticHandOptions hands;
  hands.tremor_mm = 1.0;
  hands.false_positions_per_s = 1.0;
  hands.dropouts_per_s = 0.3;
  hands.seed = 3;
  const std::vector<LeapFrame> frames = SimulateCalibrationSession(v, truth.truth, 1.5, hands);
  EXPECT_EQ(FindDwells(frames).size(), 10u);
  const LeapCalibration fitted = CalibrateFromRecording(frames, v);
  const VolumeError e = CompareOverVolume(fitted.display_from_leap, truth.truth, v);
  EXPECT_LT(e.rms_mm, 0.5) << e.max_mm;
  // A session that stops after six markers says so.
  std::vector<LeapFrame> short_session(frames.begin(), frames.begin() + static_cast<std::ptrdiff_t>(frames.size() * 6 / 10));
  try {
    CalibrateFromRecording(short_session, v);
    ADD_FAILURE();
  } catch (const InputError& err) {
    EXPECT_THAT(err.what(), ::testing::HasSubstr("6 dwells"));
  }
}

}  // namespace
}  // namespace lfd
