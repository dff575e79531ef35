#include "lfd/interact/synthetic_hands.h"

#include <gtest/gtest.h>

#include "lfd/interact/leap_recording.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

HandScript Sweep() {
  HandScript s;
  HandKey a, b;
  a.t = 0.0;
  a.palm = {-100, 200, 0};
  b.t = 2.0;
  b.palm = {100, 200, 0};
  s.keys = {a, b};
  return s;
}

TEST(SyntheticHands, FollowsItsScriptAtTheDevicesRateWithTheTremorAsked) {
  SyntheticHandOptions o;
  o.tremor_mm = 1.0;
  const std::vector<LeapFrame> frames = SynthesizeHands({Sweep()}, o);
  ASSERT_EQ(frames.size(), 221u);  // 2 s at 110 frames/s, both ends
  double sq = 0;
  for (const LeapFrame& f : frames) {
    ASSERT_EQ(f.hands.size(), 1u);
    const double t = f.timestamp_us * 1e-6;
    const Eigen::Vector3d truth(-100 + 100 * t, 200, 0);
    sq += (f.hands[0].palm_position - truth).squaredNorm();
    if (&f != &frames.back()) {
      EXPECT_NEAR(f.hands[0].palm_velocity.x(), 100.0, 1e-6);  // the script ends at rest
    }
    EXPECT_NEAR(f.hands[0].direction.norm(), 1.0, 1e-9);
  }
  EXPECT_NEAR(std::sqrt(sq / (3.0 * frames.size())), 1.0, 0.15);  // σ per axis
  // Every synthetic frame is a valid Leap frame.
  for (const LeapFrame& f : frames) LeapFrameFromJson(f.ToJson(), "synthetic");
  // Deterministic in the seed.
  EXPECT_EQ(SynthesizeHands({Sweep()}, o)[100].hands[0].palm_position, frames[100].hands[0].palm_position);
}

TEST(SyntheticHands, AddsTheDevicesAnomalies) {
  SyntheticHandOptions o;
  o.dropouts_per_s = 2.0;
  o.freezes_per_s = 2.0;
  o.false_positions_per_s = 3.0;
  HandScript s = Sweep();
  s.keys.back().t = 20.0;
  const std::vector<LeapFrame> frames = SynthesizeHands({s}, o);
  int empty = 0, frozen = 0, far = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].hands.empty()) {
      ++empty;
      continue;
    }
    const double t = frames[i].timestamp_us * 1e-6;
    const Eigen::Vector3d truth(-100 + 10 * t, 200, 0);
    if ((frames[i].hands[0].palm_position - truth).norm() > 200) ++far;
    if (i > 0 && !frames[i - 1].hands.empty() && frames[i].hands[0].palm_position == frames[i - 1].hands[0].palm_position) ++frozen;
  }
  // Expected over 20 s: ~40 dropouts of 80 ms (~3.2 s of 22 s), ~40 freezes of 150 ms, ~60 false positions.
  EXPECT_GT(empty, 150);
  EXPECT_LT(empty, 600);
  EXPECT_GT(frozen, 200);
  EXPECT_GT(far, 20);
  EXPECT_LT(far, 120);
  SyntheticHandOptions bad;
  bad.rate_hz = 0;
  EXPECT_THROW(SynthesizeHands({Sweep()}, bad), InputError);
  EXPECT_THROW(SynthesizeHands({HandScript{}}, {}), InputError);
}

}  // namespace
}  // namespace lfd
