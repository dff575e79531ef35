#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "lfd/interact/gesture_cases.h"
#include "lfd/interact/hand_pose.h"
#include "lfd/interact/leap_recording.h"
#include "lfd/interact/leap_testing.h"
#include "lfd/interact/map_navigation.h"
#include "lfd/interact/object_gestures.h"
#include "lfd/util/error.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const ExtentsBox kWide = ExtentsBox::Unbounded();

// Hands almost without tremor (a hand with none at all repeats its pose to the bit, which the
// tracker takes for the device freezing).
SyntheticHandOptions Clean() {
  SyntheticHandOptions o;
  o.tremor_mm = o.tremor_deg = 1e-3;
  return o;
}

// The state at the first frame at or after time t.
template <typename Recogniser>
auto RunUntil(Recogniser& r, const std::vector<LeapFrame>& frames, double t) {
  auto state = r.state();
  for (const LeapFrame& f : frames) {
    if (f.timestamp_us * 1e-6 > r.state().t || r.state().t == 0) state = r.Update(f);
    if (f.timestamp_us * 1e-6 >= t) break;
  }
  return state;
}

// The figure: ≥ 95% of each gesture's frames classified as intended and no spurious
// switch, with tremor, dropouts, frozen stretches and false far-off positions, over 20 seeds.
TEST(Gestures, EveryScriptedGestureIsRecognisedThroughTheDevicesNoise) {
  std::vector<GestureCase> cases = ObjectGestureCases();
  for (GestureCase& c : MapGestureCases()) cases.push_back(c);
  for (const GestureCase& c : cases) {
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const GestureScore s = ScoreGestureCase(c, NoisyHands(seed));
      // Of the frames the device reported (a frozen or dropped frame tells nothing new) …
      EXPECT_GE(s.reported_fraction(), 0.95) << c.name << " seed " << seed << " (replay: ScoreGestureCase(" << c.name
                                             << ", NoisyHands(" << seed << ")))";
      // … and of all, with a freeze of 150 ms right where the gesture starts.
      EXPECT_GE(s.fraction(), 0.9) << c.name << " seed " << seed;
      EXPECT_EQ(s.spurious_switches, 0) << c.name << " seed " << seed;
      EXPECT_GE(s.recognised_after_s, 0.0) << c.name << " seed " << seed;
      EXPECT_LT(s.recognised_after_s, 0.35) << c.name << " seed " << seed;
    }
  }
}

TEST(Gestures, RotationFollowsTheWristAboutAllThreeAxes) {
  const GestureCase c = ObjectGestureCases()[0];
  const std::vector<LeapFrame> frames = SynthesizeHands(c.hands, Clean());
  ObjectGestures g(kWide);
  const ObjectGestureState at = RunUntil(g, frames, 1.3);  // the first key: 45° about (1, 0.5, 0.3)
  EXPECT_EQ(at.mode, ObjectGesture::kRotate);
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(45 * kDeg, Eigen::Vector3d(1, 0.5, 0.3).normalized()));
  EXPECT_LT(at.pose.orientation.angularDistance(truth), 1.0 * kDeg);
  EXPECT_EQ(at.pose.position, Eigen::Vector3d::Zero());  // one hand does not move the object
}

TEST(Gestures, TwoHandsTranslateTogetherAndScaleApart) {
  const std::vector<GestureCase> cases = ObjectGestureCases();
  {
    const std::vector<LeapFrame> frames = SynthesizeHands(cases[1].hands, Clean());
    ObjectGestures g(kWide);
    const ObjectGestureState at = RunUntil(g, frames, 1.3);
    EXPECT_EQ(at.mode, ObjectGesture::kTranslate);
    // The motion before recognition (≤ 0.1 s of ~100 mm/s) is not applied.
    EXPECT_LT((at.pose.position - Eigen::Vector3d(80, 40, -30)).norm(), 12.0) << at.pose.position.transpose();
    EXPECT_DOUBLE_EQ(at.pose.scale, 1.0);
  }
  {
    const std::vector<LeapFrame> frames = SynthesizeHands(cases[2].hands, Clean());
    ObjectGestures g(kWide);
    const ObjectGestureState at = RunUntil(g, frames, 1.3);  // 200 → 320 mm apart
    EXPECT_EQ(at.mode, ObjectGesture::kScale);
    EXPECT_NEAR(at.pose.scale, 1.6, 0.1);
    EXPECT_LT(at.pose.position.norm(), 1e-9);  // scaling does not move it
  }
}

std::vector<LeapFrame> Shifted(std::vector<LeapFrame> frames, double by_s, int64_t first_id) {
  for (LeapFrame& f : frames) {
    f.timestamp_us += static_cast<int64_t>(by_s * 1e6);
    f.id += first_id;
  }
  return frames;
}

TEST(Gestures, SpinKeepsGoingAfterTheHandsLetGoUntilAOneHandGesture) {
  const GestureCase spin = ObjectGestureCases()[3];
  std::vector<LeapFrame> frames = SynthesizeHands(spin.hands, Clean());
  ObjectGestures g(kWide);
  for (const LeapFrame& f : frames) g.Update(f);
  const Eigen::Vector3d spinning = g.state().pose.spin;
  // The right wrist rolled about z; the object spins about z, faster than the wrist (gain 2).
  EXPECT_GT(spinning.norm(), 30 * kDeg);
  EXPECT_GT(std::abs(spinning.normalized().z()), 0.99);
  // The hands leave: the object keeps spinning.
  const double end = frames.back().timestamp_us * 1e-6;
  LeapFrame empty = frames.back();
  empty.hands.clear();
  empty.pointables.clear();
  const Eigen::Quaterniond before = g.state().pose.orientation;
  for (int i = 1; i <= 110; ++i) {
    empty.timestamp_us = static_cast<int64_t>((end + i / 110.0) * 1e6);
    g.Update(empty);
  }
  EXPECT_EQ(g.state().mode, ObjectGesture::kNone);
  EXPECT_NEAR(g.state().pose.orientation.angularDistance(before), std::fmod(spinning.norm(), 2 * 3.14159265358979323846), 0.05);
  // A one-hand gesture stops it.
  HandScript still;
  still.keys = {HandKey{}, HandKey{}};
  still.keys[1].t = 0.5;
  for (const LeapFrame& f : Shifted(SynthesizeHands({still}, Clean()), end + 1.1, 10000)) g.Update(f);
  EXPECT_EQ(g.state().mode, ObjectGesture::kRotate);
  EXPECT_EQ(g.state().pose.spin, Eigen::Vector3d::Zero());
}

TEST(Gestures, SpinSpeedIsProportionalToTheWristsSpeed) {
  GestureCase spin = ObjectGestureCases()[3];
  double speed[2];
  for (int k = 0; k < 2; ++k) {
    // The second run turns the wrist half as far in the same time: each key's turn from the
    // rest pose, halved.
    if (k == 1) {
      const Eigen::Matrix3d rest = HandBasis(Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, -1, 0));
      for (HandKey& key : spin.hands[1].keys) {
        const Eigen::AngleAxisd turn(HandBasis(key.direction, key.normal) * rest.transpose());
        const Eigen::Matrix3d half = Eigen::AngleAxisd(turn.angle() / 2, turn.axis()).toRotationMatrix();
        key.direction = half * Eigen::Vector3d(0, 0, -1);
        key.normal = half * Eigen::Vector3d(0, -1, 0);
      }
    }
    ObjectGestures g(kWide);
    const std::vector<LeapFrame> frames = SynthesizeHands(spin.hands, Clean());
    speed[k] = RunUntil(g, frames, 1.2).pose.spin.norm();  // mid-roll of the first second
  }
  EXPECT_NEAR(speed[0] / speed[1], 2.0, 0.1);
  EXPECT_NEAR(speed[0], 2.0 * 80 * kDeg, 0.15);  // spin_gain × the wrist's 80°/s
}

TEST(Gestures, LeavingTheSensorsRangeBoundsTheObjectAndNothingJumpsOnReturn) {
  const GestureCase translate = ObjectGestureCases()[1];
  ExtentsBox box{Eigen::Vector3d(-60, -60, -20), Eigen::Vector3d(60, 60, 20)};
  ObjectGestures g(box);
  std::vector<LeapFrame> frames = SynthesizeHands(translate.hands, Clean());
  const ObjectGestureState at = RunUntil(g, frames, 1.3);  // the hands' midpoint went (80, 40, −30)
  // Bound to the box (x and z), y short of 40 by the motion before recognition.
  EXPECT_EQ(at.pose.position.x(), 60);
  EXPECT_EQ(at.pose.position.z(), -20);
  EXPECT_GT(at.pose.position.y(), 30);
  // The hands leave the sensor (above its range), then come back elsewhere.
  LeapFrame away = frames.back();
  for (LeapHand& h : away.hands) h.palm_position.y() = 900;
  for (int i = 1; i <= 60; ++i) {
    away.timestamp_us = static_cast<int64_t>((1.3 + i / 110.0) * 1e6);
    g.Update(away);
  }
  EXPECT_TRUE(g.state().out_of_range);
  EXPECT_EQ(g.state().mode, ObjectGesture::kNone);
  EXPECT_EQ(g.state().hands, 0);
  const Eigen::Vector3d left_at = g.state().pose.position;
  HandScript l = translate.hands[0], r = translate.hands[1];
  for (HandScript* s : {&l, &r}) {
    for (HandKey& k : s->keys) k.palm += Eigen::Vector3d(-150, 100, 90);
  }
  const std::vector<LeapFrame> back = Shifted(SynthesizeHands({l, r}, Clean()), 2.0, 10000);
  Eigen::Vector3d previous = left_at;
  for (const LeapFrame& f : back) {
    const ObjectGestureState& s = g.Update(f);
    EXPECT_LT((s.pose.position - previous).norm(), 2.0) << "a jump at t " << s.t;  // ≤ 100 mm/s per frame
    previous = s.pose.position;
  }
  EXPECT_EQ(g.state().last_active_s[static_cast<size_t>(ObjectGesture::kScale)], -1.0);
  EXPECT_GT(g.state().last_active_s[static_cast<size_t>(ObjectGesture::kTranslate)], 5.0);
}

TEST(Gestures, TheTrackerDropsWhatTheDeviceGetsWrong) {
  HandScript still;
  still.keys = {HandKey{}, HandKey{}};
  still.keys[1].t = 3.0;
  SyntheticHandOptions o = Clean();
  o.false_positions_per_s = 5;
  const std::vector<LeapFrame> frames = SynthesizeHands({still}, o);
  HandTracker tracker;
  int far = 0;
  for (const LeapFrame& f : frames) {
    for (const LeapHand& h : f.hands) far += (h.palm_position - Eigen::Vector3d(0, 200, 0)).norm() > 100;
    for (const HandTrack& t : tracker.Update(f)) EXPECT_LT((t.palm - Eigen::Vector3d(0, 200, 0)).norm(), 0.01);
  }
  EXPECT_GT(far, 5);
  EXPECT_EQ(tracker.rejected_jumps() + tracker.rejected_out_of_range(), far);
  // A frame from the past is ignored.
  tracker.Update(frames.front());
  EXPECT_EQ(tracker.out_of_order_frames(), 1);
  // Unsure hands are not seen.
  LeapFrame unsure = frames.back();
  unsure.timestamp_us += 1000000;
  unsure.hands[0].confidence = 0.05;
  EXPECT_TRUE(tracker.Update(unsure).empty());
}

TEST(Gestures, OptionsAreChecked) {
  ObjectGestureOptions o;
  o.switch_s = -1;
  EXPECT_THROW(ObjectGestures(kWide, o), InputError);
  o = {};
  o.min_scale = 2;
  o.max_scale = 1;
  EXPECT_THROW(ObjectGestures(kWide, o), InputError);
  o = {};
  o.tracking.display_from_leap.setZero();
  EXPECT_THROW(ObjectGestures(kWide, o), InputError);
  MapNavigationOptions m;
  m.release_mm = 1;
  EXPECT_THROW(MapNavigator{m}, InputError);
  m = {};
  m.tracking.lost_s = 0;
  EXPECT_THROW(MapNavigator{m}, InputError);
}

TEST(MapNavigation, PanMovesTheCameraOppositeRotateAfterStillnessZoomByDistance) {
  const std::vector<GestureCase> cases = MapGestureCases();
  {
    MapNavigator m;
    const MapNavigationState at = RunUntil(m, SynthesizeHands(cases[0].hands, Clean()), 1.3);
    EXPECT_EQ(at.mode, MapGesture::kPan);
    EXPECT_LT((at.camera.position - Eigen::Vector3d(-100, -50, 0)).norm(), 0.05);
  }
  {
    MapNavigator m;
    const std::vector<LeapFrame> frames = SynthesizeHands(cases[1].hands, Clean());
    EXPECT_EQ(RunUntil(m, frames, 0.3).mode, MapGesture::kPan);     // not yet settled
    EXPECT_EQ(RunUntil(m, frames, 0.55).mode, MapGesture::kRotate);  // still for 0.4 s
    const MapNavigationState at = RunUntil(m, frames, 1.6);          // the hand turned 60° about y
    const Eigen::Quaterniond truth(Eigen::AngleAxisd(60 * kDeg, Eigen::Vector3d::UnitY()));
    EXPECT_LT(at.camera.orientation.angularDistance(truth), 1.0 * kDeg);
    EXPECT_LT(at.camera.position.norm(), 0.05);
  }
  {
    MapNavigator m;
    const MapNavigationState at = RunUntil(m, SynthesizeHands(cases[2].hands, Clean()), 1.3);  // 200 → 350 mm apart
    EXPECT_EQ(at.mode, MapGesture::kZoom);
    EXPECT_NEAR(at.camera.zoom, 1.75, 1e-3);
  }
}

// rollAndPitchCropped: the object turns about every display axis, as the wrist did (pitch most).
TEST(Gestures, RollAndPitchCroppedRotatesAboutTheAxesItsDataShows) {
  const auto file = LeapData() / "recordings" / "rollAndPitchCropped.json";
  LFD_REQUIRE_TEST_DATA(file);
  const RecordingRotation r = RotationOfRecording(ReadLeapRecording(file).frames);
  EXPECT_GT(r.rotate_frames, 0.9 * r.frames_with_hands) << r.ToJson().dump();
  for (int axis = 0; axis < 3; ++axis) EXPECT_GT(r.turned_deg[axis], 60.0) << r.ToJson().dump();
  EXPECT_GT(r.turned_deg.x(), r.turned_deg.z()) << r.ToJson().dump();
}

}  // namespace
}  // namespace lfd
