#pragma once
// Scripted gestures (docs/interaction.md "Gestures"): one case per HoloLeap gesture and per
// map-navigation gesture, as synthetic hands (synthetic_hands.h) that hold still, perform the
// gesture for four seconds (turning or moving back and forth), and hold still again; and the
// score of a recogniser on them — the share of the gesture's frames classified as intended,
// how long recognition took, and mode switches that should not have happened.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfd/interact/map_navigation.h"
#include "lfd/interact/object_gestures.h"
#include "lfd/interact/synthetic_hands.h"

namespace lfd {

struct GestureCase {
  std::string name;            // "rotate", "translate", … ("map pan", …)
  bool map = false;            // map navigation (MapGesture), else object gestures (ObjectGesture)
  std::vector<HandScript> hands;
  int intended = 0;            // the ObjectGesture or MapGesture value
  std::vector<int> precursors; // modes allowed before the gesture starts (map rotate: pan while settling)
  double from_s = 0.0, to_s = 0.0;  // the gesture itself
};

std::vector<GestureCase> ObjectGestureCases();  // rotate (three axes at once), translate, scale, spin
std::vector<GestureCase> MapGestureCases();     // pan, rotate, zoom

// The device's noise and anomalies the figures are measured with (thesis 8.2): 0.5 mm and
// 0.3° tremor, a dropout and a frozen stretch every 2 s, a far-off false position every second.
SyntheticHandOptions NoisyHands(uint64_t seed);

struct GestureScore {
  std::string name;
  int frames = 0;    // frames of the gesture (from_s … to_s)
  int correct = 0;   // of them, classified as intended
  // Frames of the gesture in which the device reported the hands (not a dropout, not a frozen
  // repeat of the frame before: in those it tells nothing a recogniser could act on), and of
  // them classified as intended.
  int reported_frames = 0, reported_correct = 0;
  double recognised_after_s = -1.0;  // from from_s to the first frame classified as intended (−1: never)
  // Switches that should not happen: into a mode neither none, intended nor a precursor, or
  // out of the intended mode during the gesture.
  int spurious_switches = 0;
  double fraction() const { return frames > 0 ? static_cast<double>(correct) / frames : 0.0; }
  double reported_fraction() const { return reported_frames > 0 ? static_cast<double>(reported_correct) / reported_frames : 0.0; }
};

GestureScore ScoreGestureCase(const GestureCase& c, const SyntheticHandOptions& hands,
                              const ObjectGestureOptions& object_options = {}, const MapNavigationOptions& map_options = {});

// What the object gestures make of a recording's hands: the share of frames with a hand that
// drive rotation, and how far the object turned about the display's x, y, z (degrees; its
// orientation sampled at least 100 ms apart, rotations summed in absolute value per axis).
struct RecordingRotation {
  int frames_with_hands = 0, rotate_frames = 0;
  Eigen::Vector3d turned_deg = Eigen::Vector3d::Zero();
  nlohmann::json ToJson() const;  // {"frames_with_hands", "rotate_frames", "turned_deg": {"x", "y", "z"}}
};
RecordingRotation RotationOfRecording(const std::vector<LeapFrame>& frames, const ObjectGestureOptions& options = {});

}  // namespace lfd
