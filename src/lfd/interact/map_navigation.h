#pragma once
// Freehand map navigation (thesis 5.3.2, Figure 5.6), gestures after a phone's map:
//
//   pan     one hand moving: the virtual camera moves the opposite way (horizontal and
//           vertical), by the palm's frame-to-frame motion;
//   rotate  one hand whose palm has stayed still (within still_mm for still_s): the camera
//           then turns as the hand turns, until the palm moves release_mm from where it
//           settled;
//   zoom    two hands: apart zooms in, together zooms out, by the ratio of their distances.
//
// The camera keeps every mode's state (a pan at a given zoom, a zoom at a given rotation);
// the switching rule and each mode's last active time are ModeSwitch's.

#include <array>
#include <deque>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "lfd/interact/hand_tracks.h"
#include "lfd/interact/mode_switch.h"

namespace lfd {

enum class MapGesture { kNone = 0, kPan, kRotate, kZoom };
inline constexpr int kNumMapGestures = 4;
const char* MapGestureName(MapGesture g);  // "none", "pan", "rotate", "zoom"

struct MapNavigationOptions {
  HandTrackOptions tracking;
  double switch_s = 0.06;     // a new mode must be indicated this long before it replaces another
  double enter_s = 0.02;              // … or is taken when there was none
  double still_mm = 8.0;      // the palm staying within this …
  double still_s = 0.4;       // … for this long starts rotation
  double release_mm = 25.0;   // the palm this far from where it settled ends rotation
  double pan_gain = 1.0;      // camera motion per palm motion (map units per display mm)
  double rotate_gain = 1.0;   // camera turn per hand turn
  double min_zoom = 0.05, max_zoom = 50.0;
  void Check() const;
};

struct MapCamera {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // map units
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // map from camera
  double zoom = 1.0;
};

struct MapNavigationState {
  double t = 0.0;
  MapGesture mode = MapGesture::kNone;
  int hands = 0;
  MapCamera camera;
  std::array<double, kNumMapGestures> last_active_s{};
  nlohmann::json ToJson() const;  // {"t", "mode", "hands", "position", "orientation" [w,x,y,z], "zoom"}
};

class MapNavigator {
 public:
  explicit MapNavigator(const MapNavigationOptions& options = {}, const MapCamera& start = {});
  const MapNavigationState& Update(const LeapFrame& frame);
  const MapNavigationState& state() const { return state_; }

 private:
  MapGesture Indicated(const std::vector<HandTrack>& hands);

  MapNavigationOptions options_;
  HandTracker tracker_;
  MapNavigationState state_;
  ModeSwitch<kNumMapGestures> switch_;
  std::deque<std::pair<double, Eigen::Vector3d>> palm_;  // the one hand's palm over the last still_s
  int64_t palm_id_ = 0;
  Eigen::Vector3d anchor_ = Eigen::Vector3d::Zero();  // where the palm settled for rotation
};

}  // namespace lfd
