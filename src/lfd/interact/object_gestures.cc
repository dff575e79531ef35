#include "lfd/interact/object_gestures.h"

#include <algorithm>
#include <cmath>

#include "lfd/util/error.h"

namespace lfd {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d RotationVector(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.normalized());
  return aa.angle() * aa.axis();
}

Eigen::Quaterniond FromRotationVector(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-15) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
}


}  // namespace

const char* ObjectGestureName(ObjectGesture g) {
  switch (g) {
    case ObjectGesture::kNone: return "none";
    case ObjectGesture::kRotate: return "rotate";
    case ObjectGesture::kTranslate: return "translate";
    case ObjectGesture::kScale: return "scale";
    case ObjectGesture::kSpin: return "spin";
  }
  return "?";
}

ExtentsBox ExtentsBox::OfDisplay(const Display& display) {
  ExtentsBox box;
  box.min = {-display.screen_width_mm() / 2, -display.screen_height_mm() / 2, -display.comfortable_back_mm()};
  box.max = {display.screen_width_mm() / 2, display.screen_height_mm() / 2, display.comfortable_front_mm()};
  return box;
}

void ObjectGestureOptions::Check() const {
  tracking.Check();
  for (const double v : {switch_s, enter_s, window_s, translate_speed_mm_s, scale_speed_mm_s, spin_min_deg_s}) {
    LFD_REQUIRE(std::isfinite(v) && v >= 0 && v < 1e6, "object gestures: every time and speed threshold must be ≥ 0 (got {})", v);
  }
  LFD_REQUIRE(window_s > 0, "object gestures: window_s must be > 0");
  LFD_REQUIRE(std::isfinite(closed_grab) && closed_grab > 0 && closed_grab <= 1, "object gestures: closed_grab {} must be within (0, 1]",
              closed_grab);
  LFD_REQUIRE(std::isfinite(scale_dominance) && scale_dominance >= 0, "object gestures: scale_dominance {} must be ≥ 0", scale_dominance);
  for (const double g : {rotate_gain, translate_gain, spin_gain}) {
    LFD_REQUIRE(std::isfinite(g) && g > 0 && g < 100, "object gestures: every gain must be within (0, 100) (got {})", g);
  }
  LFD_REQUIRE(std::isfinite(min_scale) && std::isfinite(max_scale) && min_scale > 0 && min_scale < max_scale,
              "object gestures: expected 0 < min_scale < max_scale (got {} and {})", min_scale, max_scale);
}

Eigen::Matrix4d ObjectPose::DisplayFromModel() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * orientation.normalized().toRotationMatrix();
  m.topRightCorner<3, 1>() = position;
  return m;
}

nlohmann::json ObjectGestureState::ToJson() const {
  const Eigen::Quaterniond q = pose.orientation.normalized();
  return {{"t", t},
          {"mode", ObjectGestureName(mode)},
          {"hands", hands},
          {"out_of_range", out_of_range},
          {"position", {pose.position.x(), pose.position.y(), pose.position.z()}},
          {"orientation", {q.w(), q.x(), q.y(), q.z()}},
          {"scale", pose.scale},
          {"spin", {pose.spin.x(), pose.spin.y(), pose.spin.z()}}};
}

ObjectGestures::ObjectGestures(const ExtentsBox& extents, const ObjectGestureOptions& options, const ObjectPose& start)
    : extents_(extents), options_(options), tracker_(options.tracking) {
  options.Check();
  LFD_REQUIRE((extents.min.array() <= extents.max.array()).all(), "object gestures: the extents box is empty");
  state_.pose = start;
  state_.pose.position = extents_.Clamp(start.position);
  state_.last_active_s = switch_.last_active_s();
}

ObjectGesture ObjectGestures::Indicated(const std::vector<HandTrack>& hands) {
  if (hands.empty()) return ObjectGesture::kNone;
  const auto closed = [&](const HandTrack& h) { return h.grab >= options_.closed_grab; };
  if (hands.size() == 1) return closed(hands[0]) ? ObjectGesture::kNone : ObjectGesture::kRotate;
  const bool a = closed(hands[0]), b = closed(hands[1]);
  if (a != b) return ObjectGesture::kSpin;
  if (a && b) return ObjectGesture::kNone;
  // Both open: translation or scaling, by how the midpoint and the distance moved over the window.
  const ObjectGesture two_hand =
      state_.mode == ObjectGesture::kTranslate || state_.mode == ObjectGesture::kScale ? state_.mode : ObjectGesture::kNone;
  if (two_hand_.size() < 2) return two_hand;
  const Sample& first = two_hand_.front();
  const Sample& last = two_hand_.back();
  const double span = last.t - first.t;
  if (span < 0.6 * options_.window_s) return two_hand;
  const double midpoint_speed = (last.midpoint - first.midpoint).norm() / span;
  const double distance_speed = std::abs(last.distance - first.distance) / span;
  if (distance_speed > options_.scale_speed_mm_s && distance_speed > options_.scale_dominance * midpoint_speed) {
    return ObjectGesture::kScale;
  }
  if (midpoint_speed > options_.translate_speed_mm_s) return ObjectGesture::kTranslate;
  return two_hand;  // still: the mode stays
}

void ObjectGestures::Apply(const std::vector<HandTrack>& hands, double dt) {
  ObjectPose& pose = state_.pose;
  switch (state_.mode) {
    case ObjectGesture::kNone:
      break;
    case ObjectGesture::kRotate:
      if (hands.size() == 1 && hands[0].moved) {
        const Eigen::Quaterniond turn = FromRotationVector(options_.rotate_gain * RotationVector(hands[0].rotation_delta));
        pose.orientation = (turn * pose.orientation).normalized();
      }
      break;
    case ObjectGesture::kTranslate:
      if (hands.size() == 2 && hands[0].moved && hands[1].moved) {
        pose.position = extents_.Clamp(pose.position + options_.translate_gain * 0.5 * (hands[0].palm_delta + hands[1].palm_delta));
      }
      break;
    case ObjectGesture::kScale:
      if (hands.size() == 2 && hands[0].moved && hands[1].moved) {
        if (const auto ratio = PalmDistanceRatio(hands[0], hands[1])) {
          pose.scale = std::clamp(pose.scale * *ratio, options_.min_scale, options_.max_scale);
        }
      }
      break;
    case ObjectGesture::kSpin:
      if (wrist_.size() >= 2) {
        const double span = wrist_.back().first - wrist_.front().first;
        if (span >= 0.6 * options_.window_s) {
          const Eigen::Vector3d omega = RotationVector(wrist_.back().second * wrist_.front().second.conjugate()) / span;
          if (omega.norm() > options_.spin_min_deg_s * kPi / 180) pose.spin = options_.spin_gain * omega;
        }
      }
      break;
  }
  if (state_.mode != ObjectGesture::kRotate && pose.spin.squaredNorm() > 0) {
    pose.orientation = (FromRotationVector(pose.spin * dt) * pose.orientation).normalized();
  }
}

const ObjectGestureState& ObjectGestures::Update(const LeapFrame& frame) {
  const std::vector<HandTrack>& hands = tracker_.Update(frame);
  const double t = tracker_.time_s();
  const double dt = started_ ? std::clamp(t - previous_t_, 0.0, 0.1) : 0.0;
  started_ = true;
  previous_t_ = t;

  // The windows the two-hand and spin decisions look at.
  if (hands.size() == 2 && (hands[0].id != two_hand_ids_[0] || hands[1].id != two_hand_ids_[1])) {
    two_hand_.clear();
    wrist_.clear();
    two_hand_ids_[0] = hands[0].id;
    two_hand_ids_[1] = hands[1].id;
  }
  if (hands.size() == 2 && hands[0].seen && hands[1].seen) {
    two_hand_.push_back({t, 0.5 * (hands[0].palm + hands[1].palm), (hands[0].palm - hands[1].palm).norm()});
    const HandTrack& open = hands[0].grab < options_.closed_grab ? hands[0] : hands[1];
    wrist_.emplace_back(t, open.orientation);
  }
  while (two_hand_.size() > 2 && t - two_hand_[1].t >= options_.window_s) two_hand_.erase(two_hand_.begin());
  while (wrist_.size() > 2 && t - wrist_[1].first >= options_.window_s) wrist_.erase(wrist_.begin());
  if (hands.size() != 2) {
    two_hand_.clear();
    wrist_.clear();
    two_hand_ids_[0] = two_hand_ids_[1] = 0;
  }

  const ObjectGesture indicated = Indicated(hands);
  const bool changed = hands.empty() ? switch_.Reset(t) : switch_.Offer(static_cast<int>(indicated), t, options_.switch_s, options_.enter_s);
  state_.mode = static_cast<ObjectGesture>(switch_.mode());
  if (changed && state_.mode == ObjectGesture::kRotate) state_.pose.spin.setZero();  // a one-hand gesture stops the spin
  Apply(hands, dt);  // the motion before recognition (~0.1 s) is not applied: a catch-up would jump
  state_.out_of_range = hands.empty();
  if (state_.out_of_range) state_.pose.position = extents_.Clamp(state_.pose.position);
  state_.t = t;
  state_.hands = static_cast<int>(hands.size());
  state_.last_active_s = switch_.last_active_s();
  return state_;
}

}  // namespace lfd
