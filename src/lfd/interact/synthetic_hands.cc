#include "lfd/interact/synthetic_hands.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "lfd/interact/hand_pose.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

Eigen::Quaterniond OrientationOf(const HandKey& k) { return Eigen::Quaterniond(HandBasis(k.direction, k.normal)); }

HandKey PoseAt(const HandScript& s, double t) {
  const auto& keys = s.keys;
  if (t <= keys.front().t) return keys.front();
  if (t >= keys.back().t) return keys.back();
  size_t i = 1;
  while (keys[i].t < t) ++i;
  const HandKey& a = keys[i - 1];
  const HandKey& b = keys[i];
  const double u = (t - a.t) / std::max(b.t - a.t, 1e-12);
  HandKey p;
  p.t = t;
  p.palm = (1 - u) * a.palm + u * b.palm;
  const Eigen::Matrix3d r = OrientationOf(a).slerp(u, OrientationOf(b)).toRotationMatrix();
  p.direction = r.col(0);
  p.normal = r.col(1);
  p.grab = (1 - u) * a.grab + u * b.grab;
  p.pinch = (1 - u) * a.pinch + u * b.pinch;
  return p;
}

}  // namespace

void SyntheticHandOptions::Check() const {
  LFD_REQUIRE(std::isfinite(rate_hz) && rate_hz >= 1 && rate_hz <= 1000, "synthetic hands: rate_hz {} must be 1…1000", rate_hz);
  for (const double v : {tremor_mm, tremor_deg, dropouts_per_s, dropout_s, freezes_per_s, freeze_s, false_positions_per_s,
                         false_offset_mm}) {
    LFD_REQUIRE(std::isfinite(v) && v >= 0, "synthetic hands: every rate, length and noise must be ≥ 0 (got {})", v);
  }
}

std::vector<LeapFrame> SynthesizeHands(const std::vector<HandScript>& scripts, const SyntheticHandOptions& o) {
  o.Check();
  LFD_REQUIRE(!scripts.empty(), "synthetic hands: no scripts; expected at least one hand");
  double end = 0;
  for (const HandScript& s : scripts) {
    LFD_REQUIRE(!s.keys.empty(), "synthetic hands: hand {} has no keys; expected at least one", s.id);
    for (size_t i = 1; i < s.keys.size(); ++i) {
      LFD_REQUIRE(s.keys[i].t >= s.keys[i - 1].t, "synthetic hands: hand {}'s keys go back in time at {}", s.id, i);
    }
    end = std::max(end, s.keys.back().t);
  }
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double dt = 1.0 / o.rate_hz;
  const int count = static_cast<int>(std::floor(end * o.rate_hz)) + 1;
  double dropout_until = -1, freeze_until = -1;
  std::vector<LeapFrame> frames;
  for (int i = 0; i < count; ++i) {
    const double t = i * dt;
    if (t >= dropout_until && uni(rng) < o.dropouts_per_s * dt) dropout_until = t + o.dropout_s;
    if (t >= freeze_until && uni(rng) < o.freezes_per_s * dt) freeze_until = t + o.freeze_s;
    const bool false_position = uni(rng) < o.false_positions_per_s * dt;
    LeapFrame f;
    f.id = i + 1;
    f.timestamp_us = static_cast<int64_t>(std::llround(t * 1e6));
    f.frame_rate = o.rate_hz;
    if (t < dropout_until) {
      frames.push_back(f);
      continue;
    }
    if (t < freeze_until && !frames.empty() && !frames.back().hands.empty()) {
      LeapFrame frozen = frames.back();  // the tracker repeats its last pose
      frozen.id = f.id;
      frozen.timestamp_us = f.timestamp_us;
      frames.push_back(frozen);
      continue;
    }
    for (const HandScript& s : scripts) {
      const HandKey p = PoseAt(s, t);
      const Eigen::Vector3d axis(gauss(rng), gauss(rng), gauss(rng));
      const Eigen::Matrix3d jitter =
          Eigen::AngleAxisd(o.tremor_deg * 3.14159265358979323846 / 180.0 * gauss(rng), axis.normalized()).toRotationMatrix();
      LeapHand h;
      h.id = s.id;
      h.type = s.type;
      h.palm_position = p.palm + o.tremor_mm * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      if (false_position) h.palm_position += o.false_offset_mm * axis.normalized();
      h.stabilized_palm_position = p.palm;
      h.direction = jitter * p.direction;
      h.palm_normal = jitter * p.normal;
      h.grab_strength = std::clamp(p.grab, 0.0, 1.0);
      h.pinch_strength = std::clamp(p.pinch, 0.0, 1.0);
      h.confidence = 1.0;  // false positions come with full confidence: the gestures must catch them by their jump
      const HandKey later = PoseAt(s, t + dt);
      h.palm_velocity = (later.palm - p.palm) / dt;
      LeapPointable index;
      index.id = s.id * 10 + 1;
      index.hand_id = s.id;
      index.type = 1;
      index.direction = h.direction;
      index.tip_position = h.palm_position + 80.0 * h.direction;
      index.stabilized_tip_position = p.palm + 80.0 * p.direction;
      index.length = 50.0;
      f.hands.push_back(h);
      f.pointables.push_back(index);
    }
    frames.push_back(f);
  }
  return frames;
}

}  // namespace lfd
