#pragma once
// HoloLeap's object gestures (thesis 5.3, Figure 5.4): a model on the display turned, moved,
// scaled and spun by hands over the Leap.
//
//   rotate     one open hand: the object turns as the wrist turns, about all three axes at
//              once (the hand's frame-to-frame rotation, in display axes);
//   translate  two open hands moving together at a constant distance: the object moves with
//              their midpoint;
//   scale      two open hands moving apart or together: the object scales by the change of
//              their distance;
//   spin       one palm closed, the other hand's wrist turning: the object spins at a speed
//              proportional to the wrist's (spin_gain ×), and keeps spinning after the hands
//              let go until a one-hand gesture (rotate) stops it.
//
// A state machine keeps the mode: a new mode is taken only when the hands have indicated it
// for `switch_s` (no flicker from tremor or a lost frame), it remembers when each mode was
// last active (thesis 5.3.2), and when the hands leave the sensor's range the object is bound
// to the display's extents box; motion is applied as frame-to-frame deltas, so hands returning
// anywhere pick the object up where it was left (thesis 5.3.1: nothing jumps).

#include <array>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "lfd/display/display.h"
#include "lfd/interact/hand_tracks.h"
#include "lfd/interact/mode_switch.h"

namespace lfd {

enum class ObjectGesture { kNone = 0, kRotate, kTranslate, kScale, kSpin };
inline constexpr int kNumObjectGestures = 5;
const char* ObjectGestureName(ObjectGesture g);  // "none", "rotate", "translate", "scale", "spin"

// The displayable box in display mm: the screen's extent, the comfortable depth behind and in front.
struct ExtentsBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  static ExtentsBox OfDisplay(const Display& display);
  // ±10 m: no bound worth the name (recordings analysed without a display).
  static ExtentsBox Unbounded() { return {Eigen::Vector3d::Constant(-1e4), Eigen::Vector3d::Constant(1e4)}; }
  Eigen::Vector3d Clamp(const Eigen::Vector3d& p) const { return p.cwiseMax(min).cwiseMin(max); }
};

struct ObjectGestureOptions {
  HandTrackOptions tracking;
  double switch_s = 0.06;              // a new mode must be indicated this long before it replaces another
  double enter_s = 0.02;              // … or is taken when there was none
  double closed_grab = 0.8;            // grab strength at or above: a closed palm
  double window_s = 0.1;               // two-hand motion is judged over this window
  double translate_speed_mm_s = 40.0;  // midpoint speed above this, distance steady: translation
  double scale_speed_mm_s = 40.0;      // distance changing faster than this: scaling …
  double scale_dominance = 0.7;        // … when also above this fraction of the midpoint's speed
  double rotate_gain = 1.0;            // object turn per wrist turn
  double translate_gain = 1.0;         // object motion per midpoint motion (display mm per mm)
  double spin_gain = 2.0;              // spin speed per wrist speed
  double spin_min_deg_s = 20.0;        // the wrist turning slower than this leaves the spin speed as it is
  double min_scale = 0.1, max_scale = 10.0;
  void Check() const;
};

struct ObjectPose {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // display from model
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // display mm
  double scale = 1.0;
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();  // free spin, rad/s about display axes (0: none)
  Eigen::Matrix4d DisplayFromModel() const;
};

struct ObjectGestureState {
  double t = 0.0;  // seconds, the device's clock
  ObjectGesture mode = ObjectGesture::kNone;
  int hands = 0;            // live tracks
  bool out_of_range = false;  // no hands: the object is bound to the extents box
  ObjectPose pose;
  std::array<double, kNumObjectGestures> last_active_s{};  // when each mode last drove the object (−1: never)
  // {"t", "mode", "hands", "out_of_range", "position", "orientation" [w,x,y,z], "scale", "spin"}
  nlohmann::json ToJson() const;
};

class ObjectGestures {
 public:
  ObjectGestures(const ExtentsBox& extents, const ObjectGestureOptions& options = {}, const ObjectPose& start = {});
  const ObjectGestureState& Update(const LeapFrame& frame);
  const ObjectGestureState& state() const { return state_; }
  const HandTracker& tracker() const { return tracker_; }

 private:
  ObjectGesture Indicated(const std::vector<HandTrack>& hands);
  void Apply(const std::vector<HandTrack>& hands, double dt);

  ExtentsBox extents_;
  ObjectGestureOptions options_;
  HandTracker tracker_;
  ObjectGestureState state_;
  ModeSwitch<kNumObjectGestures> switch_;
  double previous_t_ = 0.0;
  bool started_ = false;
  // The two hands' midpoint and distance, and the spinning wrist's turn, over the last window.
  struct Sample {
    double t;
    Eigen::Vector3d midpoint;
    double distance;
  };
  std::vector<Sample> two_hand_;  // oldest first, within window_s
  std::vector<std::pair<double, Eigen::Quaterniond>> wrist_;  // the open hand's orientation, within window_s
  int64_t two_hand_ids_[2] = {0, 0};
};

}  // namespace lfd
