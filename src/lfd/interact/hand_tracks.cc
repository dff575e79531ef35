#include "lfd/interact/hand_tracks.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "lfd/interact/hand_pose.h"
#include "lfd/util/error.h"

namespace lfd {

void HandTrackOptions::Check() const {
  LFD_REQUIRE(std::isfinite(min_confidence) && min_confidence >= 0 && min_confidence <= 1,
              "hand tracks: min_confidence {} must be within 0…1", min_confidence);
  LFD_REQUIRE(range_min.allFinite() && range_max.allFinite() && (range_min.array() < range_max.array()).all(),
              "hand tracks: range_min must be below range_max on every axis");
  LFD_REQUIRE(std::isfinite(max_speed_mm_s) && max_speed_mm_s > 0, "hand tracks: max_speed_mm_s {} must be > 0", max_speed_mm_s);
  LFD_REQUIRE(std::isfinite(jump_slack_mm) && jump_slack_mm >= 0, "hand tracks: jump_slack_mm {} must be ≥ 0", jump_slack_mm);
  LFD_REQUIRE(std::isfinite(lost_s) && lost_s > 0 && lost_s <= 10, "hand tracks: lost_s {} must be within (0, 10]", lost_s);
  LFD_REQUIRE(display_from_leap.allFinite() && std::abs(display_from_leap.leftCols<3>().determinant()) > 1e-9,
              "hand tracks: display_from_leap must be finite and invertible");
}

std::optional<double> PalmDistanceRatio(const HandTrack& a, const HandTrack& b) {
  const double before = ((a.palm - a.palm_delta) - (b.palm - b.palm_delta)).norm();
  if (before <= 1.0) return std::nullopt;
  return (a.palm - b.palm).norm() / before;
}

HandTracker::HandTracker(const HandTrackOptions& o) : options_(o) {
  o.Check();
  linear_ = o.display_from_leap.leftCols<3>();
  // The rotation nearest to the linear part (polar decomposition): hand orientations turn by
  // it; a calibration's scale or shear does not belong in an orientation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(linear_, Eigen::ComputeFullU | Eigen::ComputeFullV);
  rotation_ = svd.matrixU() * svd.matrixV().transpose();
  LFD_REQUIRE(rotation_.determinant() > 0, "hand tracks: display_from_leap mirrors; expected a right-handed mapping");
}

const std::vector<HandTrack>& HandTracker::Update(const LeapFrame& frame) {
  const double t = frame.timestamp_us * 1e-6;
  if (started_ && t < t_) {
    ++out_of_order_;
    return live_;
  }
  started_ = true;
  t_ = t;
  for (HandTrack& track : all_) track.moved = track.seen = false;
  for (const LeapHand& hand : frame.hands) {
    if (hand.confidence < options_.min_confidence) {
      ++rejected_confidence_;
      continue;
    }
    if ((hand.palm_position.array() < options_.range_min.array()).any() ||
        (hand.palm_position.array() > options_.range_max.array()).any()) {
      ++rejected_range_;
      continue;
    }
    const Eigen::Vector3d palm = linear_ * hand.palm_position + options_.display_from_leap.col(3);
    const Eigen::Quaterniond orientation(rotation_ * HandBasis(hand));
    auto it = std::find_if(all_.begin(), all_.end(), [&](const HandTrack& k) { return k.id == hand.id; });
    if (it != all_.end()) {
      HandTrack& track = *it;
      if (track.seen) continue;  // the same id twice in a frame: the first counts
      if (hand.palm_position == track.leap_palm && hand.direction == track.leap_direction) {
        ++frozen_;  // the device repeating its last pose to the bit (8.2): no news, the track waits
        continue;
      }
      const double dt = t - track.last_seen_s;
      if ((palm - track.palm).norm() > options_.jump_slack_mm + options_.max_speed_mm_s * dt) {
        ++rejected_jumps_;  // a far-off false position (8.2): the track keeps its last pose
        continue;
      }
      // The motion since the track was last seen — across a dropout or a freeze too: the hand
      // moved while the device said nothing (the jump gate above bounds it).
      track.moved = true;
      track.palm_delta = palm - track.palm;
      track.rotation_delta = orientation * track.orientation.conjugate();
      track.palm = palm;
      track.leap_palm = hand.palm_position;
      track.leap_direction = hand.direction;
      track.orientation = orientation;
      track.grab = hand.grab_strength;
      track.left = hand.type == "left";
      track.seen = true;
      track.last_seen_s = t;
      continue;
    }
    HandTrack track;
    track.id = hand.id;
    track.left = hand.type == "left";
    track.palm = palm;
    track.leap_palm = hand.palm_position;
    track.leap_direction = hand.direction;
    track.orientation = orientation;
    track.grab = hand.grab_strength;
    track.seen = true;
    track.first_seen_s = track.last_seen_s = t;
    all_.push_back(track);
  }
  // Tracks unseen for lost_s end; a track that keeps being refused as a jump (the hand really
  // is elsewhere, e.g. the tracker re-found it) ends too and starts again where it is.
  all_.erase(std::remove_if(all_.begin(), all_.end(), [&](const HandTrack& k) { return t - k.last_seen_s > options_.lost_s; }),
             all_.end());
  for (HandTrack& track : all_) {
    if (!track.seen) {
      track.palm_delta.setZero();
      track.rotation_delta.setIdentity();
    }
  }
  live_ = all_;
  std::stable_sort(live_.begin(), live_.end(), [](const HandTrack& a, const HandTrack& b) { return a.first_seen_s < b.first_seen_s; });
  if (live_.size() > 2) live_.resize(2);
  if (live_.size() == 2 && live_[0].palm.x() > live_[1].palm.x()) std::swap(live_[0], live_[1]);
  return live_;
}

}  // namespace lfd
