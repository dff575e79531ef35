#pragma once
// Synthetic Leap frames (docs/interaction.md): hands moved along scripted keyframes, sampled at
// the device's rate, with what the real device adds (thesis 8.2) — tremor on positions and
// orientation, dropouts (frames without the hand), frozen positions (the same pose repeated)
// and false far-off positions. Deterministic in the seed; the gesture tests and the study's
// simulated participants stand on it.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "lfd/interact/leap_frame.h"

namespace lfd {

// One hand's pose at a time, in Leap mm; poses between keys are interpolated (positions
// linearly, orientations by slerp).
struct HandKey {
  double t = 0.0;  // seconds
  Eigen::Vector3d palm = Eigen::Vector3d(0, 200, 0);
  Eigen::Vector3d direction = Eigen::Vector3d(0, 0, -1);  // palm → fingers
  Eigen::Vector3d normal = Eigen::Vector3d(0, -1, 0);     // out of the palm
  double grab = 0.0, pinch = 0.0;
};

struct HandScript {
  int id = 1;
  std::string type = "right";
  std::vector<HandKey> keys;  // increasing t, at least one
};

struct SyntheticHandOptions {
  double rate_hz = 110.0;          // the device's frame rate
  double tremor_mm = 0.5;          // σ per axis on palm and fingertip positions
  double tremor_deg = 0.3;         // σ of a small random rotation of the hand
  double dropouts_per_s = 0.0;     // starts of a dropout (no hand) per second
  double dropout_s = 0.08;
  double freezes_per_s = 0.0;      // starts of a frozen stretch (the pose repeated) per second
  double freeze_s = 0.15;
  double false_positions_per_s = 0.0;  // single frames with the palm far off
  double false_offset_mm = 400.0;
  uint64_t seed = 1;
  void Check() const;
};

// Frames from time 0 to the last key of any script; ids count from 1, timestamps in µs. Each
// hand gets an index fingertip 80 mm along its direction.
std::vector<LeapFrame> SynthesizeHands(const std::vector<HandScript>& scripts, const SyntheticHandOptions& options = {});

}  // namespace lfd
