#include "lfd/interact/map_navigation.h"

#include <algorithm>
#include <cmath>

#include "lfd/util/error.h"

namespace lfd {

const char* MapGestureName(MapGesture g) {
  switch (g) {
    case MapGesture::kNone: return "none";
    case MapGesture::kPan: return "pan";
    case MapGesture::kRotate: return "rotate";
    case MapGesture::kZoom: return "zoom";
  }
  return "?";
}

void MapNavigationOptions::Check() const {
  tracking.Check();
  for (const double v : {switch_s, enter_s, still_mm, still_s, release_mm}) {
    LFD_REQUIRE(std::isfinite(v) && v >= 0 && v < 1e6, "map navigation: every time and distance threshold must be ≥ 0 (got {})", v);
  }
  LFD_REQUIRE(still_s > 0 && release_mm > still_mm, "map navigation: expected still_s > 0 and release_mm > still_mm");
  for (const double g : {pan_gain, rotate_gain}) {
    LFD_REQUIRE(std::isfinite(g) && g > 0 && g < 1e6, "map navigation: every gain must be > 0 (got {})", g);
  }
  LFD_REQUIRE(std::isfinite(min_zoom) && std::isfinite(max_zoom) && min_zoom > 0 && min_zoom < max_zoom,
              "map navigation: expected 0 < min_zoom < max_zoom (got {} and {})", min_zoom, max_zoom);
}

nlohmann::json MapNavigationState::ToJson() const {
  const Eigen::Quaterniond q = camera.orientation.normalized();
  return {{"t", t},
          {"mode", MapGestureName(mode)},
          {"hands", hands},
          {"position", {camera.position.x(), camera.position.y(), camera.position.z()}},
          {"orientation", {q.w(), q.x(), q.y(), q.z()}},
          {"zoom", camera.zoom}};
}

MapNavigator::MapNavigator(const MapNavigationOptions& options, const MapCamera& start)
    : options_(options), tracker_(options.tracking) {
  options.Check();
  state_.camera = start;
  state_.last_active_s = switch_.last_active_s();
}

MapGesture MapNavigator::Indicated(const std::vector<HandTrack>& hands) {
  if (hands.size() >= 2) return MapGesture::kZoom;
  if (hands.empty()) return MapGesture::kNone;
  const Eigen::Vector3d& palm = hands[0].palm;
  if (state_.mode == MapGesture::kRotate) {
    return (palm - anchor_).norm() < options_.release_mm ? MapGesture::kRotate : MapGesture::kPan;
  }
  // Still for still_s: every palm of the window within still_mm of the latest.
  if (palm_.size() < 2 || palm_.back().first - palm_.front().first < 0.95 * options_.still_s) return MapGesture::kPan;
  for (const auto& [t, p] : palm_) {
    if ((p - palm).norm() > options_.still_mm) return MapGesture::kPan;
  }
  return MapGesture::kRotate;
}

const MapNavigationState& MapNavigator::Update(const LeapFrame& frame) {
  const std::vector<HandTrack>& hands = tracker_.Update(frame);
  const double t = tracker_.time_s();
  if (hands.size() != 1 || hands[0].id != palm_id_) palm_.clear();
  if (hands.size() == 1) {
    palm_id_ = hands[0].id;
    if (hands[0].seen) palm_.emplace_back(t, hands[0].palm);
    while (palm_.size() > 2 && t - palm_[1].first >= options_.still_s) palm_.pop_front();
  }
  const MapGesture indicated = Indicated(hands);
  const bool changed = hands.empty() ? switch_.Reset(t) : switch_.Offer(static_cast<int>(indicated), t, options_.switch_s, options_.enter_s);
  state_.mode = static_cast<MapGesture>(switch_.mode());
  if (changed && state_.mode == MapGesture::kRotate) anchor_ = hands[0].palm;

  MapCamera& camera = state_.camera;
  switch (state_.mode) {
    case MapGesture::kNone:
      break;
    case MapGesture::kPan:
      if (hands.size() == 1 && hands[0].moved) {
        // The camera moves opposite to the hand, in the screen's plane (horizontal, vertical).
        const Eigen::Vector3d d(hands[0].palm_delta.x(), hands[0].palm_delta.y(), 0.0);
        camera.position -= options_.pan_gain / camera.zoom * (camera.orientation * d);
      }
      break;
    case MapGesture::kRotate:
      if (hands.size() == 1 && hands[0].moved) {
        const Eigen::AngleAxisd turn(hands[0].rotation_delta.normalized());
        camera.orientation =
            (Eigen::Quaterniond(Eigen::AngleAxisd(options_.rotate_gain * turn.angle(), turn.axis())) * camera.orientation).normalized();
      }
      break;
    case MapGesture::kZoom:
      if (hands.size() == 2 && hands[0].moved && hands[1].moved) {
        if (const auto ratio = PalmDistanceRatio(hands[0], hands[1])) {
          camera.zoom = std::clamp(camera.zoom * *ratio, options_.min_zoom, options_.max_zoom);
        }
      }
      break;
  }
  state_.t = t;
  state_.hands = static_cast<int>(hands.size());
  state_.last_active_s = switch_.last_active_s();
  return state_;
}

}  // namespace lfd
