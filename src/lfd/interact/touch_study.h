#pragma once
// The direct-touch study (thesis 5.4.2): trials of three tiles with one red target; a 2D
// condition (tiles at the screen plane) and a 3D condition (0–7 cm in front); 11 trials per
// condition, the conditions' order random per participant (seeded); the completion time runs
// from the tiles' appearance to the touch of the target (touch.h: inside its sphere of
// confusion widened by 15 mm, for 0.5 s). A session runs on any stream of frames — live from
// the Leap service, a recording, or a simulated participant (closed loop: the simulated hand
// reacts, moves by Fitts' law to where it judges the target, dwells, and corrects when no
// touch registers).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lfd/display/display.h"
#include "lfd/interact/interactive_view.h"
#include "lfd/interact/leap_calibration.h"
#include "lfd/interact/leap_frame.h"
#include "lfd/interact/synthetic_hands.h"
#include "lfd/interact/touch.h"

namespace lfd {

enum class TouchCondition { k2D = 0, k3D = 1 };
const char* TouchConditionName(TouchCondition c);  // "2D", "3D"

struct TouchStudyOptions {
  int trials_per_condition = 11;
  double tile_mm = 30.0;
  double plane_2d_mm = 0.0;        // 2D: the tiles' centres this far in front of the screen plane
  double depth_3d_min_mm = 0.0;    // 3D: centres between these depths in front (thesis: 0–7 cm)
  double depth_3d_max_mm = 70.0;
  double edge_margin_mm = 30.0;    // tiles this far inside the screen's edges
  double min_separation_mm = 70.0; // tile centres at least this far apart
  double pause_s = 1.0;            // after a touch, the next tiles appear this much later
  double timeout_s = 30.0;         // a trial not touched by then ends unfinished
  TouchOptions touch;
  void Check() const;
};

struct PlannedTrial {
  int participant = 0;
  int order = 0;        // 0: the participant's first condition, 1: the second
  TouchCondition condition = TouchCondition::k2D;
  int index = 0;        // within the condition
  TouchTrial tiles;
};

// A participant's trials in the order shown. Deterministic in (seed, participant).
std::vector<PlannedTrial> PlanTouchSession(int participant, const Display& display, const TouchStudyOptions& options, uint64_t seed);

struct TrialResult {
  PlannedTrial trial;
  double appeared_s = 0.0;     // the device's clock
  double completion_s = -1.0;  // appearance → touch of the target; −1 when unfinished
  int wrong_touches = 0;       // touches of the grey tiles on the way
};

// Measures a session from its frames.
class TouchSession {
 public:
  TouchSession(const Display& display, std::vector<PlannedTrial> trials, const Affine34& display_from_leap,
               const TouchStudyOptions& options = {});
  // One frame (timestamps increasing). The first trial appears at the first frame.
  void Update(const LeapFrame& frame);
  bool done() const { return next_ >= trials_.size() && !current_; }
  // The trial shown now (nullptr during a pause and after the last).
  const PlannedTrial* current() const { return current_ ? &trials_[*current_] : nullptr; }
  double shown_at_s() const { return shown_at_; }  // when the current (or last) trial appeared
  const std::vector<TrialResult>& results() const { return results_; }

 private:
  void Show(double t);
  const Display& display_;
  std::vector<PlannedTrial> trials_;
  LeapCalibration leap_;
  TouchStudyOptions options_;
  std::optional<TouchDetector> detector_;
  std::optional<size_t> current_;
  size_t next_ = 0;
  double shown_at_ = 0.0, pause_until_ = -1.0;
  bool started_ = false;
  std::vector<TrialResult> results_;
};

// A simulated participant (docs/interaction.md "The direct-touch study").
struct SimulatedParticipantOptions {
  double reaction_s = 0.6, reaction_sd_s = 0.15;   // tiles seen → the hand starts (finding the red one)
  double fitts_a_s = 0.2, fitts_b_2d_s = 0.15;     // movement time a + b·log2(D/W + 1), 2D …
  double fitts_b_3d_s = 0.22;                      // … and 3D (an extra dimension to locate)
  double aim_sd_mm = 3.0;                          // where the hand aims, σ per lateral axis
  double depth_sd_2d_mm = 3.0;                     // the judged depth of a tile, σ, 2D …
  double depth_sd_3d_mm = 9.0;                     // … and 3D (depth on the display is judged worse)
  double correction_s = 0.3;                       // no touch after the dwell: correct after this
  double skill_sd = 0.3;                           // per participant, σ of log speed (people differ)
  SyntheticHandOptions hands;                      // the device's rate, tremor and anomalies
  void Check() const;
};

// The frames of one simulated session (the hand's index tip driven through the Leap frame by
// the inverse of display_from_leap). Deterministic in seed.
std::vector<LeapFrame> SimulateTouchSession(const std::vector<PlannedTrial>& trials, const Display& display,
                                            const Affine34& display_from_leap, const TouchStudyOptions& study,
                                            const SimulatedParticipantOptions& participant, uint64_t seed);

// A simulated participant's answer file (questionnaires.h format): workload ratings alike in
// both conditions, user experience alike but for novelty, higher in 3D (thesis 5.4.2's finding,
// as a model). Deterministic in seed.
nlohmann::json SimulateAnswers(int participant, uint64_t seed);

}  // namespace lfd
